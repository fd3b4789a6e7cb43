#include "aspect/camera/camera.h"

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

#include "aspect/util/input_file.h"

namespace aspect::camera {

using nlohmann::json;

namespace {

bool finite(const auto& m) {
  return m.allFinite();
}

std::string inQuotes(std::string_view name) {
  return "\"" + std::string(name) + "\"";
}

// Validation messages are phrased around a parameter name, e.g. `"up" must not be parallel to
// the view direction`; the caller prefixes them ("camera: " or "cam.json: field ").
Error fail(const std::string& prefix, const std::string& what) {
  return Error{prefix + what};
}

std::optional<std::string> checkSize(int width, int height) {
  if (width < 1 || width > kMaxImageSize)
    return "\"width\" must be an integer in [1, " + std::to_string(kMaxImageSize) + "]";
  if (height < 1 || height > kMaxImageSize)
    return "\"height\" must be an integer in [1, " + std::to_string(kMaxImageSize) + "]";
  return std::nullopt;
}

// Numbers in messages: four significant digits, exponents without '+' or leading zeros (1e-300).
std::string shortNumber(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", x);
  const std::string s = buffer;
  const size_t e = s.find('e');
  if (e == std::string::npos) return s;
  std::string exponent = s.substr(e + 1);
  const bool negative = exponent.front() == '-';
  exponent.erase(0, 1);
  exponent.erase(0, std::min(exponent.find_first_not_of('0'), exponent.size() - 1));
  return s.substr(0, e) + "e" + (negative ? "-" : "") + exponent;
}

std::optional<std::string> withinReach(const char* field, const Vec3& p) {
  const double distance = p.stableNorm();
  if (distance <= kMaxEyeDistance) return std::nullopt;
  return inQuotes(field) + " must be within " + shortNumber(kMaxEyeDistance) +
         " of the origin (got a distance of " + shortNumber(distance) + ")";
}

// The rotation rows (right, down, forward) of a camera at `eye` looking at `target`.
std::optional<std::string> lookAtRotation(const Vec3& eye, const Vec3& target, const Vec3& up,
                                          Mat3* R) {
  if (!finite(eye)) return "\"eye\" must be 3 finite numbers";
  if (!finite(target)) return "\"target\" must be 3 finite numbers";
  if (!finite(up)) return "\"up\" must be 3 finite numbers";
  if (auto e = withinReach("eye", eye)) return e;
  if (auto e = withinReach("target", target)) return e;
  // Within reach, the difference is finite, and exact when the two are close (Sterbenz), so
  // any non-zero difference is a direction; the stable norms survive tiny and huge vectors.
  const Vec3 view = target - eye;
  if (!(view.stableNorm() > 0.0)) return "\"target\" must differ from \"eye\"";
  if (!(up.stableNorm() > 0.0)) return "\"up\" must not be zero";
  const Vec3 f = view.stableNormalized();
  const Vec3 rightRaw = f.cross(up.stableNormalized());
  if (!(rightRaw.norm() > 1e-6)) return "\"up\" must not be parallel to the view direction";
  const Vec3 right = rightRaw.normalized();
  const Vec3 down = f.cross(right);
  R->row(0) = right.transpose();
  R->row(1) = down.transpose();
  R->row(2) = f.transpose();
  return std::nullopt;
}

// Which form a camera came in, so that a limit names the field the user wrote.
enum class Form { LookAt, KRt, P };

// The limits of camera.h on K (K(2,2) = 1, positive focal lengths) of the K/R/t and P forms;
// look-ats check their own fields instead.
std::optional<std::string> intrinsicsProblem(const Mat3& K, int width, int height,
                                             bool orthographic, Form form) {
  const std::string field = form == Form::P ? "\"P\"" : "\"K\"";
  const std::string its = form == Form::P ? "its " : "";
  for (int axis = 0; axis < 2; ++axis) {
    const double size = axis == 0 ? width : height;
    const double f = K(axis, axis);
    const std::string entry =
        its + "K[" + std::to_string(axis) + "][" + std::to_string(axis) + "] = " + shortNumber(f);
    const char* across = axis == 0 ? "across the width" : "down the height";
    if (orthographic) {
      const double view = size / f;  // f is in pixels per world unit
      if (!(view >= kMinViewSize && view <= kMaxViewSize))
        return field + " must give an orthographic view between " + shortNumber(kMinViewSize) +
               " and " + shortNumber(kMaxViewSize) + " world units across (" + entry + " gives " +
               shortNumber(view) + " " + across + ")";
    } else {
      const double fov = 2.0 * std::atan(0.5 * size / f) * 180.0 / kPi;
      if (!(fov >= kMinFovDegrees && fov <= kMaxFovDegrees))
        return field + " must give a field of view between " + shortNumber(kMinFovDegrees) +
               " and " + shortNumber(kMaxFovDegrees) + " degrees (" + entry + " gives " +
               shortNumber(fov) + " " + across + ")";
    }
    const double offset = std::abs(K(axis, 2) - 0.5 * size) / size;
    if (!(offset <= kMaxPrincipalPointOffset))
      return field + " must put the principal point within " +
             shortNumber(kMaxPrincipalPointOffset) + " image sizes of the image's centre (" + its +
             "K[" + std::to_string(axis) + "][2] = " + shortNumber(K(axis, 2)) + " is " +
             shortNumber(offset) + (axis == 0 ? " widths" : " heights") + " away)";
  }
  if (!(std::abs(K(0, 1)) <= K(0, 0)))
    return field + " must have a skew K[0][1] no larger than K[0][0] (" + its +
           "K[0][1] = " + shortNumber(K(0, 1)) + ", K[0][0] = " + shortNumber(K(0, 0)) + ")";
  return std::nullopt;
}

}  // namespace

// Builds cameras after validation; messages are prefixed by the caller's context.
class CameraBuilder {
 public:
  static Expected<Camera> make(const Mat3& Kin, const Mat3& Rin, const Vec3& t, int width,
                               int height, bool orthographic, const std::string& prefix,
                               Form form) {
    if (auto e = checkSize(width, height)) return fail(prefix, *e);
    if (!finite(Kin)) return fail(prefix, "\"K\" must contain finite numbers");
    if (!finite(Rin)) return fail(prefix, "\"R\" must contain finite numbers");
    if (!finite(t)) return fail(prefix, "\"t\" must be 3 finite numbers");
    const double kScale = Kin.cwiseAbs().maxCoeff();
    if (std::abs(Kin(1, 0)) > 1e-12 * kScale || std::abs(Kin(2, 0)) > 1e-12 * kScale ||
        std::abs(Kin(2, 1)) > 1e-12 * kScale)
      return fail(prefix, "\"K\" must be upper triangular");
    if (!(Kin(2, 2) > 0.0)) return fail(prefix, "\"K\" must have K[2][2] > 0");
    Mat3 K = Kin / Kin(2, 2);
    K(1, 0) = K(2, 0) = K(2, 1) = 0.0;
    if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0))
      return fail(prefix, "\"K\" must have positive focal lengths K[0][0] and K[1][1]");
    if (orthographic && (K(0, 1) != 0.0))
      return fail(prefix, "\"K\" of an orthographic camera must have no skew");
    const double orthoError = (Rin * Rin.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff();
    if (!(orthoError <= 1e-6))
      return fail(prefix, "\"R\" must be orthonormal (R R^T = I within 1e-6)");
    if (!(std::abs(Rin.determinant() - 1.0) <= 1e-6))
      return fail(prefix, "\"R\" must be a rotation (determinant +1, not a reflection)");
    // Snap to the nearest rotation so that R^T is its exact inverse.
    Eigen::JacobiSVD<Mat3> svd(Rin, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Mat3 R = svd.matrixU() * svd.matrixV().transpose();
    if (form != Form::LookAt) {
      if (auto e = intrinsicsProblem(K, width, height, orthographic, form)) return fail(prefix, *e);
      // The eye is -R^T t, as far from the origin as t is long.
      const double distance = t.stableNorm();
      if (!(distance <= kMaxEyeDistance))
        return fail(prefix, std::string(form == Form::P ? "\"P\"" : "\"t\"") + " puts " +
                                (orthographic ? "the view's centre " : "the eye ") +
                                shortNumber(distance) + " from the origin; it must be within " +
                                shortNumber(kMaxEyeDistance));
    }

    Camera c;
    c.K_ = K;
    c.Kinv_ = K.inverse();
    c.R_ = R;
    c.t_ = t;
    c.width_ = width;
    c.height_ = height;
    c.orthographic_ = orthographic;
    return c;
  }

  static Expected<Camera> lookAt(const Vec3& eye, const Vec3& target, const Vec3& up,
                                 double fovYDegrees, int width, int height,
                                 const std::string& prefix) {
    if (auto e = checkSize(width, height)) return fail(prefix, *e);
    Mat3 R;
    if (auto e = lookAtRotation(eye, target, up, &R)) return fail(prefix, *e);
    if (!(fovYDegrees >= kMinFovDegrees && fovYDegrees <= kMaxFovDegrees))
      return fail(prefix, "\"fov_y_deg\" must be between " + shortNumber(kMinFovDegrees) + " and " +
                              shortNumber(kMaxFovDegrees) + " degrees (got " +
                              shortNumber(fovYDegrees) + ")");
    const double f = 0.5 * height / std::tan(0.5 * fovYDegrees * kPi / 180.0);
    Mat3 K = Mat3::Identity();
    K(0, 0) = K(1, 1) = f;
    K(0, 2) = 0.5 * width;
    K(1, 2) = 0.5 * height;
    return make(K, R, -R * eye, width, height, false, prefix, Form::LookAt);
  }

  static Expected<Camera> orthographicLookAt(const Vec3& eye, const Vec3& target, const Vec3& up,
                                             double heightWorld, int width, int height,
                                             const std::string& prefix) {
    if (auto e = checkSize(width, height)) return fail(prefix, *e);
    Mat3 R;
    if (auto e = lookAtRotation(eye, target, up, &R)) return fail(prefix, *e);
    const std::string range =
        "between " + shortNumber(kMinViewSize) + " and " + shortNumber(kMaxViewSize);
    if (!(heightWorld >= kMinViewSize && heightWorld <= kMaxViewSize))
      return fail(prefix,
                  "\"height_world\" must be " + range + " (got " + shortNumber(heightWorld) + ")");
    const double widthWorld = heightWorld * width / height;
    if (!(widthWorld >= kMinViewSize && widthWorld <= kMaxViewSize))
      return fail(prefix, "\"height_world\" must make the view " + range +
                              " wide (height_world x width / height = " + shortNumber(widthWorld) +
                              ")");
    const double f = height / heightWorld;  // pixels per world unit
    Mat3 K = Mat3::Identity();
    K(0, 0) = K(1, 1) = f;
    K(0, 2) = 0.5 * width;
    K(1, 2) = 0.5 * height;
    return make(K, R, -R * eye, width, height, true, prefix, Form::LookAt);
  }

  static Expected<Camera> fromP(const Mat34& Pin, int width, int height,
                                const std::string& prefix) {
    if (auto e = checkSize(width, height)) return fail(prefix, *e);
    if (!finite(Pin)) return fail(prefix, "\"P\" must contain finite numbers");
    const Mat34& P = Pin;
    const Mat3 M = P.leftCols<3>();
    const double norm = M.norm();
    if (!(norm > 0.0) || !(std::abs(M.determinant()) > 1e-12 * norm * norm * norm))
      return fail(prefix, "\"P\" is singular (its left 3x3 block has no inverse)");
    // RQ decomposition M = K Q by Gram-Schmidt from the last row up: K comes out upper
    // triangular with a positive diagonal. Then det Q = +1, flipping the sign of the whole
    // (homogeneous) P if needed: -M = K (-Q).
    Mat3 K = Mat3::Zero(), Q;
    const Vec3 m1 = M.row(0).transpose(), m2 = M.row(1).transpose(), m3 = M.row(2).transpose();
    K(2, 2) = m3.norm();
    const Vec3 q3 = m3 / K(2, 2);
    K(1, 2) = m2.dot(q3);
    Vec3 q2 = m2 - K(1, 2) * q3;
    K(1, 1) = q2.norm();
    q2 /= K(1, 1);
    K(0, 2) = m1.dot(q3);
    K(0, 1) = m1.dot(q2);
    Vec3 q1 = m1 - K(0, 1) * q2 - K(0, 2) * q3;
    K(0, 0) = q1.norm();
    q1 /= K(0, 0);
    Q.row(0) = q1.transpose();
    Q.row(1) = q2.transpose();
    Q.row(2) = q3.transpose();
    Vec3 p4 = P.col(3);
    if (Q.determinant() < 0.0) {
      Q = -Q;
      p4 = -p4;
    }
    const double s = K(2, 2);
    K /= s;
    p4 /= s;
    const Vec3 t = K.triangularView<Eigen::Upper>().solve(p4);
    return make(K, Q, t, width, height, false, prefix, Form::P);
  }
};

Expected<Camera> Camera::lookAt(const Vec3& eye, const Vec3& target, const Vec3& up,
                                double fovYDegrees, int width, int height) {
  return CameraBuilder::lookAt(eye, target, up, fovYDegrees, width, height, "camera: ");
}

Expected<Camera> Camera::orthographicLookAt(const Vec3& eye, const Vec3& target, const Vec3& up,
                                            double heightWorld, int width, int height) {
  return CameraBuilder::orthographicLookAt(eye, target, up, heightWorld, width, height, "camera: ");
}

Expected<Camera> Camera::fromKRt(const Mat3& K, const Mat3& R, const Vec3& t, int width,
                                 int height) {
  return CameraBuilder::make(K, R, t, width, height, false, "camera: ", Form::KRt);
}

Expected<Camera> Camera::fromP(const Mat34& P, int width, int height) {
  return CameraBuilder::fromP(P, width, height, "camera: ");
}

// ---- JSON -------------------------------------------------------------------------------------

namespace {

class JsonReader {
 public:
  JsonReader(const json& j, std::string source) : j_(j), source_(std::move(source)) {}

  Error error(std::string_view field, const std::string& what) const {
    return Error{source_ + ": field " + inQuotes(field) + " " + what};
  }
  bool has(const char* field) const { return j_.contains(field); }

  Expected<int> size(const char* field) const {
    if (!has(field)) return error(field, "is missing");
    const json& v = j_[field];
    const std::string range = "[1, " + std::to_string(kMaxImageSize) + "]";
    if (!v.is_number_integer()) return error(field, "must be an integer in " + range);
    const auto n = v.get<int64_t>();
    if (n < 1 || n > kMaxImageSize) return error(field, "must be an integer in " + range);
    return static_cast<int>(n);
  }

  Expected<double> number(const char* field, const std::string& requirement) const {
    if (!has(field)) return error(field, "is missing");
    const json& v = j_[field];
    if (!v.is_number()) return error(field, "must be " + requirement);
    const double x = v.get<double>();
    if (!std::isfinite(x)) return error(field, "must be " + requirement);
    return x;
  }

  template <int Rows, int Cols>
  Expected<Eigen::Matrix<double, Rows, Cols>> matrix(const char* field) const {
    const std::string shape = Cols == 1 ? "an array of " + std::to_string(Rows) + " finite numbers"
                                        : "a " + std::to_string(Rows) + "x" + std::to_string(Cols) +
                                              " array (rows) of finite numbers";
    if (!has(field)) return error(field, "is missing");
    const json& v = j_[field];
    Eigen::Matrix<double, Rows, Cols> m;
    if (!v.is_array() || v.size() != Rows) return error(field, "must be " + shape);
    for (int r = 0; r < Rows; ++r) {
      if constexpr (Cols == 1) {
        if (!v[r].is_number() || !std::isfinite(v[r].template get<double>()))
          return error(field, "must be " + shape);
        m(r) = v[r].template get<double>();
      } else {
        const json& row = v[r];
        if (!row.is_array() || row.size() != Cols) return error(field, "must be " + shape);
        for (int c = 0; c < Cols; ++c) {
          if (!row[c].is_number() || !std::isfinite(row[c].template get<double>()))
            return error(field, "must be " + shape);
          m(r, c) = row[c].template get<double>();
        }
      }
    }
    return m;
  }

  const std::string& source() const { return source_; }

 private:
  const json& j_;
  std::string source_;
};

template <int Rows, int Cols>
json matrixToJson(const Eigen::Matrix<double, Rows, Cols>& m) {
  json out = json::array();
  for (int r = 0; r < Rows; ++r) {
    if constexpr (Cols == 1) {
      out.push_back(m(r));
    } else {
      json row = json::array();
      for (int c = 0; c < Cols; ++c) row.push_back(m(r, c));
      out.push_back(row);
    }
  }
  return out;
}

}  // namespace

Expected<Camera> Camera::fromJson(const json& j, const std::string& sourceName) {
  if (!j.is_object()) return Error{sourceName + ": a camera must be a JSON object"};
  static const std::set<std::string> kKnown = {
      "width",        "height",       "eye", "target", "up", "fov_y_deg",
      "orthographic", "height_world", "K",   "R",      "t",  "P"};
  for (const auto& [key, value] : j.items())
    if (!kKnown.count(key))
      return Error{sourceName + ": unknown field " + inQuotes(key) +
                   " (a camera has \"width\", \"height\" and either \"eye\", \"target\", "
                   "\"up\", \"fov_y_deg\" (or \"orthographic\" and \"height_world\"), or \"K\", "
                   "\"R\", \"t\", or \"P\")"};

  const JsonReader in(j, sourceName);
  const std::string fieldPrefix = sourceName + ": field ";
  auto width = in.size("width");
  if (!width) return width.error();
  auto height = in.size("height");
  if (!height) return height.error();

  bool orthographic = false;
  if (in.has("orthographic")) {
    if (!j["orthographic"].is_boolean()) return in.error("orthographic", "must be true or false");
    orthographic = j["orthographic"].get<bool>();
  }
  if (in.has("height_world") && !orthographic)
    return in.error("height_world", "needs \"orthographic\": true");

  auto firstOf = [&](std::initializer_list<const char*> fields) -> const char* {
    for (const char* f : fields)
      if (in.has(f)) return f;
    return nullptr;
  };
  const char* lookAtField = firstOf({"eye", "target", "up"});
  const char* kField = firstOf({"K", "R", "t"});
  const char* pField = firstOf({"P"});
  const bool lookAtForm = lookAtField, kForm = kField, pForm = pField;
  if (int(lookAtForm) + int(kForm) + int(pForm) > 1) {
    const char* first = lookAtForm ? lookAtField : kField;
    const char* second = pForm ? pField : kField;
    return Error{sourceName + ": field " + inQuotes(second) + " cannot be combined with " +
                 inQuotes(first) + " (choose one camera form)"};
  }
  if (!lookAtForm && !kForm && !pForm)
    return Error{sourceName +
                 ": a camera needs \"eye\", \"target\", \"up\" and \"fov_y_deg\" (or "
                 "\"height_world\" when orthographic), or \"K\", \"R\" and \"t\", or \"P\""};

  if (lookAtForm) {
    auto eye = in.matrix<3, 1>("eye");
    if (!eye) return eye.error();
    auto target = in.matrix<3, 1>("target");
    if (!target) return target.error();
    auto up = in.matrix<3, 1>("up");
    if (!up) return up.error();
    if (orthographic) {
      if (in.has("fov_y_deg"))
        return in.error("fov_y_deg", "does not apply to orthographic cameras (use height_world)");
      auto hw = in.number("height_world", "a number between " + shortNumber(kMinViewSize) +
                                              " and " + shortNumber(kMaxViewSize));
      if (!hw) return hw.error();
      return CameraBuilder::orthographicLookAt(*eye, *target, *up, *hw, *width, *height,
                                               fieldPrefix);
    }
    auto fov = in.number("fov_y_deg", "a number of degrees between " + shortNumber(kMinFovDegrees) +
                                          " and " + shortNumber(kMaxFovDegrees));
    if (!fov) return fov.error();
    return CameraBuilder::lookAt(*eye, *target, *up, *fov, *width, *height, fieldPrefix);
  }
  if (in.has("fov_y_deg")) return in.error("fov_y_deg", "belongs to the eye/target/up form");
  if (kForm) {
    auto K = in.matrix<3, 3>("K");
    if (!K) return K.error();
    auto R = in.matrix<3, 3>("R");
    if (!R) return R.error();
    auto t = in.matrix<3, 1>("t");
    if (!t) return t.error();
    if (orthographic && in.has("height_world"))
      return in.error("height_world", "belongs to the eye/target/up form (K gives the scale)");
    return CameraBuilder::make(*K, *R, *t, *width, *height, orthographic, fieldPrefix, Form::KRt);
  }
  if (orthographic) return in.error("orthographic", "is not supported with \"P\"");
  auto P = in.matrix<3, 4>("P");
  if (!P) return P.error();
  return CameraBuilder::fromP(*P, *width, *height, fieldPrefix);
}

Expected<Camera> Camera::load(const std::filesystem::path& path) {
  auto text = readInputFile(path, kCameraFileLimit);
  if (!text.ok()) return text.error();
  return parse(*text, path.string());
}

Expected<Camera> Camera::parse(std::string_view text, const std::string& sourceName) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // syntax errors and numbers out of range
    return Error{sourceName + ": invalid JSON: " + e.what()};
  }
  return fromJson(j, sourceName);
}

json Camera::toJson() const {
  json j;
  j["width"] = width_;
  j["height"] = height_;
  const double centreTolerance = 1e-9 * std::max(width_, height_);
  const bool simple = K_(0, 0) == K_(1, 1) && K_(0, 1) == 0.0 &&
                      std::abs(K_(0, 2) - 0.5 * width_) <= centreTolerance &&
                      std::abs(K_(1, 2) - 0.5 * height_) <= centreTolerance;
  if (simple) {
    const Vec3 eye = position();
    j["eye"] = matrixToJson<3, 1>(eye);
    j["target"] = matrixToJson<3, 1>(Vec3(eye + forward()));
    j["up"] = matrixToJson<3, 1>(Vec3(-R_.row(1).transpose()));
    if (orthographic_) {
      j["orthographic"] = true;
      j["height_world"] = height_ / K_(1, 1);
    } else {
      j["fov_y_deg"] = 2.0 * std::atan(0.5 * height_ / K_(1, 1)) * 180.0 / kPi;
    }
    return j;
  }
  if (orthographic_) j["orthographic"] = true;
  j["K"] = matrixToJson<3, 3>(K_);
  j["R"] = matrixToJson<3, 3>(R_);
  j["t"] = matrixToJson<3, 1>(t_);
  return j;
}

// ---- Geometry ---------------------------------------------------------------------------------

Eigen::Isometry3d Camera::cameraFromWorld() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_;
  T.translation() = t_;
  return T;
}

Eigen::Isometry3d Camera::worldFromCamera() const {
  return cameraFromWorld().inverse();
}

Vec3 Camera::position() const {
  return -(R_.transpose() * t_);
}

Vec3 Camera::forward() const {
  return R_.row(2).transpose();
}

CameraRay Camera::ray(double px, double py) const {
  const Vec3 pixel(px, py, 1.0);
  if (orthographic_) {
    Vec3 local = Kinv_ * pixel;  // (x, y, 1) in camera coordinates
    local.z() = 0.0;
    return {R_.transpose() * (local - t_), forward()};
  }
  return {position(), (R_.transpose() * (Kinv_ * pixel)).normalized()};
}

std::optional<Vec2> Camera::project(const Vec3& world, double* depth) const {
  const Vec3 x = R_ * world + t_;
  if (depth) *depth = x.z();
  if (orthographic_) {
    if (!(x.z() >= 0.0)) return std::nullopt;
    const Vec3 p = K_ * Vec3(x.x(), x.y(), 1.0);
    return Vec2(p.x(), p.y());
  }
  if (!(x.z() > 0.0)) return std::nullopt;
  const Vec3 p = K_ * x;
  return Vec2(p.x() / p.z(), p.y() / p.z());
}

Camera Camera::resized(int width, int height) const {
  ASPECT_CHECK_MSG(!checkSize(width, height),
                   "resized(" + std::to_string(width) + ", " + std::to_string(height) + ")");
  Camera c = *this;
  const double sx = double(width) / width_, sy = double(height) / height_;
  c.K_.row(0) *= sx;
  c.K_.row(1) *= sy;
  c.Kinv_ = c.K_.inverse();
  c.width_ = width;
  c.height_ = height;
  return c;
}

Camera framingCamera(const Bounds3& bounds, int width, int height) {
  Vec3 centre = Vec3::Zero();
  double radius = 1.0;
  if (!bounds.empty() && std::isfinite(bounds.diagonal())) {
    centre = bounds.center();
    // A single point (or a box too small for its norm) is framed as a unit sphere around it.
    if (bounds.diagonal() > 0.0) radius = 0.5 * bounds.diagonal();
  }
  // Three-quarter view: 35 degrees to the right of the front (+z), 25 degrees above (+y up).
  const double azimuth = 35.0 * kPi / 180.0, elevation = 25.0 * kPi / 180.0;
  const Vec3 toEye(std::sin(azimuth) * std::cos(elevation), std::sin(elevation),
                   std::cos(azimuth) * std::cos(elevation));
  constexpr double kFovY = 40.0, kMargin = 1.1;
  const double halfY = 0.5 * kFovY * kPi / 180.0;
  const double halfX = std::atan(std::tan(halfY) * width / height);
  // Far from the origin a tiny surface's eye would round onto its centre: stay a few thousand
  // units in the last place away, so the view always has a direction.
  const double distance = std::max(kMargin * radius / std::sin(std::min(halfX, halfY)),
                                   1e-12 * centre.lpNorm<Eigen::Infinity>());
  auto camera =
      Camera::lookAt(centre + distance * toEye, centre, Vec3::UnitY(), kFovY, width, height);
  ASPECT_CHECK_MSG(camera.ok(), camera.ok() ? "" : camera.error().message);
  return std::move(camera).value();
}

}  // namespace aspect::camera
