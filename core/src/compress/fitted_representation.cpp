#include "aspect/compress/fitted_representation.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numeric>

#include <random>
#include "aspect/compress/chart_blend.h"

#include "aspect/compress/image_representation.h"
#include "aspect/directions/octahedral.h"
#include "aspect/io/image_io.h"

namespace aspect::compress {
namespace {

constexpr int kMaxInputs = 5;
constexpr size_t kMaxTrainingSamples = 16384;  // per chart, a random subset past it
constexpr int kBatch = 32;
constexpr int kMaxHiddenUnits = 256, kMaxGaussians = 256;
using Inputs = std::array<float, kMaxInputs>;

int inputCount(FittedModel model) {
  return model == FittedModel::Network5 ? 5 : 4;
}

// The model's inputs: the grid point, in [-1, 1]^2, and the direction, as a world vector (five
// inputs) or projected stereographically into the chart's centre frame (four).
Inputs inputsOf(const manifold::Atlas& atlas, int chart, const manifold::Frame& frame,
                const Vec2& st, const Vec3& outgoing, FittedModel model) {
  const Vec2 g = gridFromChart(atlas, chart, st);
  Inputs x{float(2.0 * g.x() - 1.0), float(2.0 * g.y() - 1.0), 0.0f, 0.0f, 0.0f};
  if (model == FittedModel::Network5) {
    for (int i = 0; i < 3; ++i) x[size_t(2 + i)] = float(outgoing[i]);
  } else {
    // Directions behind the frame's plane would go to infinity; they are held at radius 4
    // (76 degrees past the horizon), where no sample of an outward view lies.
    const Vec3 l = frame.toLocal(outgoing);
    const double denominator = std::max(1.0 + l.y(), 0.125);
    x[2] = float(std::clamp(l.x() / denominator, -4.0, 4.0));
    x[3] = float(std::clamp(l.z() / denominator, -4.0, 4.0));
  }
  return x;
}

struct Example {
  Inputs x;
  std::array<float, 3> y;  // sRGB
};

// Adam over some ranges of the parameters (the others are left alone): one step each call.
struct Adam {
  std::vector<float> m, v;
  std::vector<int> steps;  // per parameter: a parameter first trained late starts its own count
  explicit Adam(size_t count) : m(count, 0.0f), v(count, 0.0f), steps(count, 0) {}
  void update(std::vector<float>& parameters, const std::vector<float>& gradient, float rate,
              std::initializer_list<std::pair<size_t, size_t>> ranges) {
    constexpr float b1 = 0.9f, b2 = 0.999f, eps = 1e-8f;
    for (const auto& [begin, end] : ranges)
      for (size_t i = begin; i < end; ++i) {
        const int step = ++steps[i];
        m[i] = b1 * m[i] + (1 - b1) * gradient[i];
        v[i] = b2 * v[i] + (1 - b2) * gradient[i] * gradient[i];
        const float c1 = 1.0f - std::pow(b1, float(step)), c2 = 1.0f - std::pow(b2, float(step));
        parameters[i] -= rate * (m[i] / c1) / (std::sqrt(v[i] / c2) + eps);
      }
  }
};

// ---- The network: W1 (H x I), b1 (H), W2 (3 x H), b2 (3).

size_t networkSize(int inputs, int hidden) {
  return size_t(hidden) * (inputs + 1) + 3 * (hidden + 1);
}

void evaluateNetwork(const float* p, int inputs, int hidden, const Inputs& x, float* hiddenOut,
                     float* y) {
  const float* w1 = p;
  const float* b1 = w1 + size_t(hidden) * inputs;
  const float* w2 = b1 + hidden;
  const float* b2 = w2 + size_t(3) * hidden;
  for (int k = 0; k < hidden; ++k) {
    float a = b1[k];
    for (int i = 0; i < inputs; ++i) a += w1[size_t(k) * inputs + i] * x[size_t(i)];
    hiddenOut[k] = std::tanh(a);
  }
  for (int c = 0; c < 3; ++c) {
    float a = b2[c];
    for (int k = 0; k < hidden; ++k) a += w2[size_t(c) * hidden + k] * hiddenOut[k];
    y[c] = a;
  }
}

std::vector<float> trainNetwork(const std::vector<Example>& data, int inputs, int hidden,
                                int epochs, std::mt19937& rng) {
  std::vector<float> p(networkSize(inputs, hidden));
  // Xavier-uniform weights; the output bias starts at the mean colour.
  std::uniform_real_distribution<float> first(-std::sqrt(6.0f / float(inputs + hidden)),
                                              std::sqrt(6.0f / float(inputs + hidden)));
  std::uniform_real_distribution<float> second(-std::sqrt(6.0f / float(hidden + 3)),
                                               std::sqrt(6.0f / float(hidden + 3)));
  const size_t b1 = size_t(hidden) * inputs, w2 = b1 + size_t(hidden), b2 = w2 + 3 * size_t(hidden);
  for (size_t i = 0; i < b1; ++i) p[i] = first(rng);
  for (size_t i = w2; i < b2; ++i) p[i] = second(rng);
  for (const Example& e : data)
    for (int c = 0; c < 3; ++c) p[b2 + size_t(c)] += e.y[size_t(c)] / float(data.size());
  Adam adam(p.size());
  std::vector<float> gradient(p.size());
  std::vector<float> h(static_cast<size_t>(hidden)), dh(static_cast<size_t>(hidden));
  std::vector<size_t> order(data.size());
  std::iota(order.begin(), order.end(), 0);
  for (int epoch = 0; epoch < epochs; ++epoch) {
    // The rate falls from 0.01 to 0.001 over the epochs.
    const float rate = 0.01f * std::pow(0.1f, float(epoch) / float(std::max(epochs - 1, 1)));
    std::shuffle(order.begin(), order.end(), rng);
    for (size_t start = 0; start < order.size(); start += kBatch) {
      std::fill(gradient.begin(), gradient.end(), 0.0f);
      const size_t end = std::min(order.size(), start + kBatch);
      for (size_t n = start; n < end; ++n) {
        const Example& e = data[order[n]];
        float y[3];
        evaluateNetwork(p.data(), inputs, hidden, e.x, h.data(), y);
        std::fill(dh.begin(), dh.end(), 0.0f);
        for (int c = 0; c < 3; ++c) {
          const float r = y[c] - e.y[size_t(c)];
          gradient[b2 + size_t(c)] += r;
          for (int k = 0; k < hidden; ++k) {
            gradient[w2 + size_t(c) * hidden + size_t(k)] += r * h[size_t(k)];
            dh[size_t(k)] += r * p[w2 + size_t(c) * hidden + size_t(k)];
          }
        }
        for (int k = 0; k < hidden; ++k) {
          const float da = dh[size_t(k)] * (1.0f - h[size_t(k)] * h[size_t(k)]);
          gradient[b1 + size_t(k)] += da;
          for (int i = 0; i < inputs; ++i)
            gradient[size_t(k) * inputs + size_t(i)] += da * e.x[size_t(i)];
        }
      }
      const float scale = 1.0f / float(end - start);
      for (float& g : gradient) g *= scale;
      adam.update(p, gradient, rate, {{0, p.size()}});
    }
  }
  return p;
}

// ---- The mixture: a constant colour (3), then per Gaussian its centre (4), log widths (4) and
// colour (3).

constexpr size_t kGaussianSize = 11;
constexpr float kMinLogWidth = -4.6f, kMaxLogWidth = 1.4f;  // widths 0.01 to 4

void evaluateMixture(const float* p, int gaussians, const Inputs& x, float* y, float* g = nullptr) {
  for (int c = 0; c < 3; ++c) y[c] = p[c];
  for (int j = 0; j < gaussians; ++j) {
    const float* q = p + 3 + size_t(j) * kGaussianSize;
    float e = 0.0f;
    for (int i = 0; i < 4; ++i) {
      const float d = (x[size_t(i)] - q[i]) * std::exp(-q[4 + i]);
      e += 0.5f * d * d;
    }
    const float value = e < 30.0f ? std::exp(-e) : 0.0f;
    if (g) g[j] = value;
    for (int c = 0; c < 3; ++c) y[c] += q[8 + c] * value;
  }
}

// One pass of Adam over the data, on the constant and the Gaussians [first, last).
void mixtureEpoch(std::vector<float>& p, int gaussians, int first, int last,
                  const std::vector<Example>& data, std::vector<size_t>& order, Adam& adam,
                  float rate, std::mt19937& rng) {
  std::vector<float> gradient(p.size()), g(static_cast<size_t>(gaussians));
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t start = 0; start < order.size(); start += kBatch) {
    std::fill(gradient.begin(), gradient.end(), 0.0f);
    const size_t end = std::min(order.size(), start + kBatch);
    for (size_t n = start; n < end; ++n) {
      const Example& e = data[order[n]];
      float y[3];
      evaluateMixture(p.data(), gaussians, e.x, y, g.data());
      float r[3];
      for (int c = 0; c < 3; ++c) {
        r[c] = y[c] - e.y[size_t(c)];
        gradient[size_t(c)] += r[c];
      }
      for (int j = first; j < last; ++j) {
        if (g[size_t(j)] == 0.0f) continue;
        const size_t at = 3 + size_t(j) * kGaussianSize;
        const float* q = p.data() + at;
        float* dq = gradient.data() + at;
        const float R = r[0] * q[8] + r[1] * q[9] + r[2] * q[10];
        for (int i = 0; i < 4; ++i) {
          const float inverse = std::exp(-2.0f * q[4 + i]);
          const float d = e.x[size_t(i)] - q[i];
          dq[i] += R * g[size_t(j)] * d * inverse;
          dq[4 + i] += R * g[size_t(j)] * d * d * inverse;
        }
        for (int c = 0; c < 3; ++c) dq[8 + c] += r[c] * g[size_t(j)];
      }
    }
    const float scale = 1.0f / float(end - start);
    for (float& v : gradient) v *= scale;
    adam.update(p, gradient, rate,
                {{0, 3}, {3 + size_t(first) * kGaussianSize, 3 + size_t(last) * kGaussianSize}});
    for (int j = first; j < last; ++j)
      for (int i = 0; i < 4; ++i) {
        float& w = p[3 + size_t(j) * kGaussianSize + 4 + size_t(i)];
        w = std::clamp(w, kMinLogWidth, kMaxLogWidth);
      }
  }
}

std::vector<float> trainMixture(const std::vector<Example>& data, int gaussians, int epochs,
                                std::mt19937& rng) {
  std::vector<float> p(3 + size_t(gaussians) * kGaussianSize, 0.0f);
  for (const Example& e : data)
    for (int c = 0; c < 3; ++c) p[size_t(c)] += e.y[size_t(c)] / float(data.size());
  // The Gaussians not placed yet have no colour, so they add nothing.
  for (int j = 0; j < gaussians; ++j)
    for (int i = 0; i < 4; ++i) p[3 + size_t(j) * kGaussianSize + 4 + size_t(i)] = kMinLogWidth;
  Adam adam(p.size());
  std::vector<size_t> order(data.size());
  std::iota(order.begin(), order.end(), 0);
  const int perGaussian = std::max(2, epochs / (2 * std::max(gaussians, 1)));
  for (int j = 0; j < gaussians; ++j) {
    // Greedy: the new Gaussian goes where the mixture so far errs most, with that error as its
    // colour, and is fitted alone.
    size_t worst = 0;
    float worstError = -1.0f;
    std::array<float, 3> worstResidual{};
    for (size_t n = 0; n < data.size(); ++n) {
      float y[3];
      evaluateMixture(p.data(), j, data[n].x, y);
      float error = 0.0f;
      for (int c = 0; c < 3; ++c)
        error += (y[c] - data[n].y[size_t(c)]) * (y[c] - data[n].y[size_t(c)]);
      if (error > worstError) {
        worstError = error;
        worst = n;
        for (int c = 0; c < 3; ++c) worstResidual[size_t(c)] = data[n].y[size_t(c)] - y[c];
      }
    }
    float* q = p.data() + 3 + size_t(j) * kGaussianSize;
    for (int i = 0; i < 4; ++i) {
      q[i] = data[worst].x[size_t(i)];
      q[4 + i] = std::log(i < 2 ? 0.2f : 0.4f);
    }
    for (int c = 0; c < 3; ++c) q[8 + c] = worstResidual[size_t(c)];
    for (int e = 0; e < perGaussian; ++e)
      mixtureEpoch(p, gaussians, j, j + 1, data, order, adam, 0.01f, rng);
  }
  // Then all together, the rate falling from 0.005 to 0.0005.
  const int joint = std::max(1, epochs / 2);
  for (int e = 0; e < joint; ++e)
    mixtureEpoch(p, gaussians, 0, gaussians, data, order, adam,
                 0.005f * std::pow(0.1f, float(e) / float(std::max(joint - 1, 1))), rng);
  return p;
}

}  // namespace

const char* fittedModelName(FittedModel model) {
  switch (model) {
    case FittedModel::Network5:
      return "network5";
    case FittedModel::Network4:
      return "network4";
    case FittedModel::Mixture:
      return "mixture";
  }
  return "?";
}

std::optional<FittedRepresentation> FittedRepresentation::fit(const samples::SampleStore& store,
                                                              const FitOptions& requested,
                                                              const ProgressCallback& progress,
                                                              FitStats* stats) {
  const auto start = std::chrono::steady_clock::now();
  const manifold::Atlas& atlas = store.atlas();
  FittedRepresentation rep;
  rep.atlas_ = &atlas;
  rep.options_ = requested;
  FitOptions& options = rep.options_;
  options.hiddenUnits = std::clamp(options.hiddenUnits, 1, kMaxHiddenUnits);
  options.gaussians = std::clamp(options.gaussians, 1, kMaxGaussians);
  options.epochs = std::max(options.epochs, 1);
  const int charts = atlas.chartCount();
  rep.charts_.resize(size_t(charts));
  struct ChartFigures {
    long samples = 0;
    double before = 0.0, after = 0.0;  // sums of squares
  };
  std::vector<ChartFigures> figures(static_cast<size_t>(charts));
  std::atomic<int> done{0};
  std::atomic<bool> cancelled{false};
  const int inputs = inputCount(options.model);
  tbb::parallel_for(0, charts, [&](int c) {
    if (cancelled.load()) return;
    const samples::ChartBins& cb = store.chart(c);
    ChartModel& model = rep.charts_[size_t(c)];
    if (auto frame = atlas.frame(c, chartFromGrid(atlas, c, Vec2(0.5, 0.5)))) model.frame = *frame;
    std::vector<Example> data;
    for (const samples::BinnedSample& s : cb.samples) {
      if (store.sourceWeight(s.source) <= 0.0f) continue;
      Example e;
      e.x = inputsOf(atlas, c, model.frame, cb.st(s), directions::decodeOctahedral(s.direction),
                     options.model);
      for (int ch = 0; ch < 3; ++ch) e.y[size_t(ch)] = io::linearToSrgb(std::max(s.rgb[ch], 0.0f));
      data.push_back(e);
    }
    std::mt19937 rng(options.seed * 1000003u + uint32_t(c));
    if (data.size() > kMaxTrainingSamples) {
      std::shuffle(data.begin(), data.end(), rng);
      data.resize(kMaxTrainingSamples);
    }
    if (!data.empty()) {
      model.parameters = options.model == FittedModel::Mixture
                             ? trainMixture(data, options.gaussians, options.epochs, rng)
                             : trainNetwork(data, inputs, options.hiddenUnits, options.epochs, rng);
      std::array<double, 3> mean{};
      for (const Example& e : data)
        for (int ch = 0; ch < 3; ++ch) mean[size_t(ch)] += e.y[size_t(ch)] / double(data.size());
      ChartFigures& f = figures[size_t(c)];
      std::vector<float> h(size_t(options.hiddenUnits));
      for (const Example& e : data) {
        float y[3];
        if (options.model == FittedModel::Mixture)
          evaluateMixture(model.parameters.data(), options.gaussians, e.x, y);
        else
          evaluateNetwork(model.parameters.data(), inputs, options.hiddenUnits, e.x, h.data(), y);
        for (int ch = 0; ch < 3; ++ch) {
          f.before += std::pow(mean[size_t(ch)] - e.y[size_t(ch)], 2);
          f.after += std::pow(double(y[ch]) - e.y[size_t(ch)], 2);
        }
      }
      f.samples = long(data.size());
    }
    const int finished = ++done;
    if (progress && (finished % 16 == 0 || finished == charts) &&
        !progress(double(finished) / charts))
      cancelled = true;
  });
  if (cancelled.load()) return std::nullopt;
  if (stats) {
    *stats = FitStats();
    double before = 0.0, after = 0.0;
    for (size_t c = 0; c < figures.size(); ++c) {
      stats->samples += figures[c].samples;
      stats->charts += !rep.charts_[c].parameters.empty();
      before += figures[c].before;
      after += figures[c].after;
    }
    stats->bytes = rep.parameterCount() * sizeof(float);
    const double values = 3.0 * double(std::max(stats->samples, 1L));
    stats->rmsBefore = std::sqrt(before / values);
    stats->rmsAfter = std::sqrt(after / values);
    stats->seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return rep;
}

size_t FittedRepresentation::parameterCount() const {
  size_t sum = 0;
  for (const ChartModel& c : charts_) sum += c.parameters.size();
  return sum;
}

std::optional<Vec3> FittedRepresentation::radianceInChart(int chart, const Vec2& st,
                                                          const Vec3& outgoing) const {
  const ChartModel& model = charts_[size_t(chart)];
  if (model.parameters.empty()) return std::nullopt;
  const Inputs x = inputsOf(*atlas_, chart, model.frame, st, outgoing, options_.model);
  float y[3];
  if (options_.model == FittedModel::Mixture) {
    evaluateMixture(model.parameters.data(), options_.gaussians, x, y);
  } else {
    float h[kMaxHiddenUnits];
    evaluateNetwork(model.parameters.data(), inputCount(options_.model), options_.hiddenUnits, x, h,
                    y);
  }
  return Vec3(io::srgbToLinear(std::max(y[0], 0.0f)), io::srgbToLinear(std::max(y[1], 0.0f)),
              io::srgbToLinear(std::max(y[2], 0.0f)));
}

std::optional<Vec3> FittedRepresentation::radiance(const subd::PtexCoord& p,
                                                   const Vec3& outgoing) const {
  return blendOverCharts(
      *atlas_, p, [&](int chart, const Vec2& st) { return radianceInChart(chart, st, outgoing); });
}

}  // namespace aspect::compress
