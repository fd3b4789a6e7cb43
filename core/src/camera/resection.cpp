#include "aspect/camera/resection.h"

#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "aspect/util/input_file.h"

namespace aspect::camera {
namespace {

// The unknowns: a rotation (axis times angle) applied after the starting one, the translation,
// and the log of the focal length (kept positive), relative to the starting camera.
using Params = Eigen::Matrix<double, 7, 1>;

struct Model {
  Mat3 startRotation;
  Vec3 startTranslation;
  double startFocal;
  Vec2 principal;
  double aspect;  // fy / fx, kept
  double skew;    // K(0,1) / fx, kept

  Mat3 rotation(const Params& x) const {
    const Vec3 w = x.head<3>();
    const double angle = w.norm();
    const Mat3 turn =
        angle > 0.0 ? Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() : Mat3::Identity();
    return turn * startRotation;
  }
  Mat3 K(const Params& x) const {
    const double f = startFocal * std::exp(x(6));
    Mat3 k;
    k << f, skew * f, principal.x(), 0, aspect * f, principal.y(), 0, 0, 1;
    return k;
  }
  Vec3 translation(const Params& x) const { return startTranslation + x.segment<3>(3); }
};

// Eigen's Levenberg-Marquardt asks for a functor of this shape (NumericalDiff adds the Jacobian).
struct Residuals {
  using Scalar = double;
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };

  const Model* model;
  std::span<const Correspondence> points;
  double scale;  // residuals in units of the image's size, so the tolerances mean the same

  int inputs() const { return 7; }
  int values() const { return int(2 * points.size()); }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
    const Params p = x;
    const Mat3 R = model->rotation(p), K = model->K(p);
    const Vec3 t = model->translation(p);
    for (size_t i = 0; i < points.size(); ++i) {
      const Vec3 c = R * points[i].world + t;
      // Behind the eye: a large, smooth penalty rather than a projection through infinity.
      const double z = std::max(c.z(), 1e-9);
      const Vec3 q = K * (c / z);
      r(2 * i) = (q.x() - points[i].pixel.x()) / scale;
      r(2 * i + 1) = (q.y() - points[i].pixel.y()) / scale;
      if (c.z() <= 1e-9) r(2 * i) += (1e-9 - c.z()) * 1e3, r(2 * i + 1) += (1e-9 - c.z()) * 1e3;
    }
    return 0;
  }
};

}  // namespace

Expected<Resection> solveCamera(const Camera& initial, std::span<const Correspondence> points) {
  if (points.size() < size_t(kMinCorrespondences))
    return Error{"solving a camera takes at least " + std::to_string(kMinCorrespondences) +
                 " points picked on the image and on the surface (got " +
                 std::to_string(points.size()) + ")"};
  if (initial.orthographic())
    return Error{"an orthographic camera cannot be solved from points (give the camera instead)"};
  for (const Correspondence& c : points)
    if (!c.pixel.allFinite() || !c.world.allFinite()) return Error{"a picked point is not finite"};
  // Surface points on one line leave the roll about it free.
  const Vec3 first = points[0].world;
  Vec3 along = Vec3::Zero();
  double spread = 0.0, off = 0.0;
  for (const Correspondence& c : points) spread = std::max(spread, (c.world - first).norm());
  for (const Correspondence& c : points)
    if ((c.world - first).norm() > along.norm()) along = c.world - first;
  if (along.norm() > 0.0) along.normalize();
  for (const Correspondence& c : points) {
    const Vec3 d = c.world - first;
    off = std::max(off, (d - d.dot(along) * along).norm());
  }
  if (!(spread > 0.0) || off <= 1e-6 * spread)
    return Error{"the points picked on the surface lie on one line; pick points spread over it"};

  const Mat3& K = initial.K();
  // The principal point at the image's centre, as a photograph's is near enough: the starting
  // camera's may have been moved with its image (camera/image_alignment.h), which says nothing
  // of where the lens's axis met the picture.
  const Model model{initial.cameraFromWorldRotation(),
                    initial.cameraFromWorldTranslation(),
                    K(0, 0),
                    Vec2(0.5 * initial.width(), 0.5 * initial.height()),
                    K(1, 1) / K(0, 0),
                    K(0, 1) / K(0, 0)};
  const double scale = std::max(initial.width(), initial.height());
  Residuals residuals{&model, points, scale};
  Eigen::NumericalDiff<Residuals> withJacobian(residuals);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals>> solver(withJacobian);
  solver.parameters.maxfev = 4000;
  solver.parameters.xtol = 1e-12;
  solver.parameters.ftol = 1e-12;
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7);
  solver.minimize(x);
  if (!x.allFinite()) return Error{"no camera fits the picked points"};

  const Params p = x;
  auto solved = Camera::fromKRt(model.K(p), model.rotation(p), model.translation(p),
                                initial.width(), initial.height());
  if (!solved)
    return Error{"the camera that fits the points is not one Aspect can trace (" +
                 solved.error().message + ")"};
  Resection out{*solved, 0.0, 0.0};
  double sum = 0.0;
  for (const Correspondence& c : points) {
    double depth = 0.0;
    const auto q = solved->project(c.world, &depth);
    if (!q || !(depth > 0.0))
      return Error{"no camera in front of every picked surface point fits them (check the pairs)"};
    const double e = (*q - c.pixel).norm();
    sum += e * e;
    out.worstErrorPixels = std::max(out.worstErrorPixels, e);
  }
  out.rmsErrorPixels = std::sqrt(sum / double(points.size()));
  return out;
}

Expected<std::vector<Correspondence>> parseCorrespondences(std::string_view text,
                                                           const std::string& sourceName) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    return Error{sourceName + ": invalid JSON: " + e.what()};
  }
  if (!j.is_array())
    return Error{sourceName + ": must be a list of {\"pixel\": [x, y], \"surface\": [x, y, z]}"};
  std::vector<Correspondence> points;
  for (size_t i = 0; i < j.size(); ++i) {
    const nlohmann::json& p = j[i];
    const std::string where = sourceName + ": point " + std::to_string(i) + ": ";
    auto numbers = [&](const char* field, size_t count) -> Expected<std::vector<double>> {
      if (!p.is_object() || !p.contains(field))
        return Error{where + "field \"" + field + "\" is missing"};
      const nlohmann::json& v = p[field];
      std::vector<double> out;
      if (v.is_array() && v.size() == count)
        for (const nlohmann::json& x : v)
          if (x.is_number() && std::isfinite(x.get<double>())) out.push_back(x.get<double>());
      if (out.size() != count)
        return Error{where + "field \"" + field + "\" must be " + std::to_string(count) +
                     " finite numbers"};
      return out;
    };
    auto pixel = numbers("pixel", 2);
    if (!pixel) return pixel.error();
    auto surface = numbers("surface", 3);
    if (!surface) return surface.error();
    points.push_back(
        {Vec2((*pixel)[0], (*pixel)[1]), Vec3((*surface)[0], (*surface)[1], (*surface)[2])});
  }
  return points;
}

Expected<std::vector<Correspondence>> loadCorrespondences(const std::filesystem::path& path) {
  auto text = readInputFile(path, kPointsFileLimit);
  if (!text.ok()) return text.error();
  return parseCorrespondences(*text, path.string());
}

std::string correspondencesToJson(std::span<const Correspondence> points) {
  nlohmann::json j = nlohmann::json::array();
  for (const Correspondence& c : points)
    j.push_back({{"pixel", {c.pixel.x(), c.pixel.y()}},
                 {"surface", {c.world.x(), c.world.y(), c.world.z()}}});
  return j.dump(2) + "\n";
}

}  // namespace aspect::camera
