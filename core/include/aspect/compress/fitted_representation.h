#pragma once
// The seed's other two compact forms of the emitted-light function, fitted per chart to the
// chart's samples (sections 7.3 and 7.4), measured beside the image and wavelet representations:
//
//   * a network with one hidden layer (tanh units, linear outputs), trained by backpropagation
//     (Adam, mini-batches): the five-input form takes the chart's grid point (s, t) and the world
//     direction toward the eye; the four-input form (s, t) and that direction projected
//     stereographically into one local frame, at the chart's centre (valid where the chart does
//     not curve much, as the seed says);
//   * a Gaussian mixture over the same four coordinates: a constant plus K axis-aligned
//     Gaussians, each with its own centre, widths and colour, placed greedily (each new one at
//     the sample the others explain worst) and refined by gradient descent, the seed's "naive,
//     greedy gradient descent procedure".
//
// Colours are fitted sRGB-encoded, the way pictures are compared. Training is per chart, the
// charts in parallel; each chart's random numbers come from the seed and the chart alone, so a
// seed gives the same parameters on any number of threads. Lookups blend the charts by their
// weights, like every other representation. Written here because the seed's models are small and
// specific, and no packaged library trains them without pulling in a framework.

#include <cstdint>
#include <optional>
#include <vector>

#include "aspect/manifold/atlas.h"
#include "aspect/samples/sample_store.h"
#include "aspect/util/progress.h"

namespace aspect::compress {

enum class FittedModel { Network5, Network4, Mixture };
const char* fittedModelName(FittedModel model);  // "network5", "network4", "mixture"

struct FitOptions {
  FittedModel model = FittedModel::Network5;
  int hiddenUnits = 12;  // the network's (the seed tried 5 to 20), 1 to 256
  int gaussians = 16;    // the mixture's, 1 to 256
  int epochs = 60;       // passes over each chart's samples
  uint32_t seed = 1;
};

struct FitStats {
  double seconds = 0.0;
  long samples = 0;        // trained on
  int charts = 0;          // with a model
  size_t bytes = 0;        // the parameters, as floats
  double rmsBefore = 0.0;  // over the samples, sRGB: the chart's mean colour alone
  double rmsAfter = 0.0;   // the fitted model
};

class FittedRepresentation {
 public:
  // Fits every chart with samples; nullopt if `progress` cancelled. The store's atlas must
  // outlive the result.
  static std::optional<FittedRepresentation> fit(const samples::SampleStore& store,
                                                 const FitOptions& options = {},
                                                 const ProgressCallback& progress = {},
                                                 FitStats* stats = nullptr);

  // The colour of surface point `p` toward `outgoing` (unit, surface to eye), blended over the
  // charts there; nullopt where no chart has a model.
  std::optional<Vec3> radiance(const subd::PtexCoord& p, const Vec3& outgoing) const;
  std::optional<Vec3> radianceInChart(int chart, const Vec2& st, const Vec3& outgoing) const;

  FittedModel model() const { return options_.model; }
  size_t parameterCount() const;

 private:
  struct ChartModel {
    std::vector<float> parameters;  // empty: no samples
    manifold::Frame frame;          // at the chart's centre (four-coordinate inputs)
  };
  FittedRepresentation() = default;

  const manifold::Atlas* atlas_ = nullptr;
  FitOptions options_;
  std::vector<ChartModel> charts_;
};

}  // namespace aspect::compress
