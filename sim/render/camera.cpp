#include "sim/render/camera.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/physics/sensors.hpp"

namespace hexapod::render {
namespace {

using Eigen::Vector3d;

double ParseNumber(std::string_view text, std::string_view what) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v)) {
    throw std::invalid_argument(std::string(what) + ": '" + std::string(text) +
                                "' is not a number");
  }
  return v;
}

std::string Number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

}  // namespace

void ValidateFrameSize(FrameSize size) {
  if (size.width < kMinFrameSide || size.width > kMaxFrameSize.width ||
      size.height < kMinFrameSide || size.height > kMaxFrameSize.height) {
    throw std::invalid_argument("frame size " + FormatFrameSize(size) +
                                " is out of range: width must be " + std::to_string(kMinFrameSide) +
                                ".." + std::to_string(kMaxFrameSize.width) + " and height " +
                                std::to_string(kMinFrameSide) + ".." +
                                std::to_string(kMaxFrameSize.height));
  }
}

FrameSize ParseFrameSize(std::string_view text) {
  const auto bad = [&] {
    return std::invalid_argument("frame size '" + std::string(text) +
                                 "' is not WIDTHxHEIGHT (e.g. 640x480)");
  };
  const auto x = text.find('x');
  if (x == std::string_view::npos) throw bad();
  FrameSize size;
  const auto parse_int = [&](std::string_view part, int& out) {
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), out);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size()) throw bad();
  };
  parse_int(text.substr(0, x), size.width);
  parse_int(text.substr(x + 1), size.height);
  ValidateFrameSize(size);
  return size;
}

std::string FormatFrameSize(FrameSize size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

std::string_view CameraModeName(CameraMode mode) {
  switch (mode) {
    case CameraMode::kFollow:
      return "follow";
    case CameraMode::kOrbit:
      return "orbit";
    case CameraMode::kFixed:
      return "fixed";
    case CameraMode::kTop:
      return "top";
  }
  return "?";
}

void Camera::Validate() const {
  const auto fail = [](const std::string& what) { throw std::invalid_argument("camera " + what); };
  if (!(fov_deg >= 10.0 && fov_deg <= 120.0)) fail("fov must be in [10, 120] degrees");
  if (mode == CameraMode::kFixed) {
    if (!eye.allFinite() || !target.allFinite()) fail("eye and target must be finite");
    if ((eye - target).norm() < 0.05) fail("eye and target must be at least 0.05 m apart");
    return;
  }
  if (!(distance_m >= 0.3 && distance_m <= 50.0)) fail("dist must be in [0.3, 50] m");
  if (mode == CameraMode::kTop) return;
  if (!std::isfinite(azimuth_deg)) fail("az must be finite");
  if (!(elevation_deg > -89.0 && elevation_deg < 89.0)) fail("el must be in (-89, 89) degrees");
}

Camera ParseCamera(std::string_view text) {
  const auto colon = text.find(':');
  const std::string_view name = text.substr(0, colon);
  Camera c;
  if (name == "follow") {
    c.mode = CameraMode::kFollow;
  } else if (name == "orbit") {
    c.mode = CameraMode::kOrbit;
  } else if (name == "fixed") {
    c.mode = CameraMode::kFixed;
  } else if (name == "top") {
    c.mode = CameraMode::kTop;
    c.distance_m = 3.5;
  } else {
    throw std::invalid_argument("unknown camera '" + std::string(name) +
                                "' (follow, orbit, fixed or top)");
  }
  // Each mode's keys and the field each one sets.
  std::map<std::string_view, double*> keys = {{"fov", &c.fov_deg}};
  if (c.mode == CameraMode::kFollow || c.mode == CameraMode::kOrbit) {
    keys.insert({{"az", &c.azimuth_deg}, {"el", &c.elevation_deg}, {"dist", &c.distance_m}});
  } else if (c.mode == CameraMode::kTop) {
    keys.emplace("dist", &c.distance_m);
  } else {
    keys.insert({{"x", &c.eye.x()},
                 {"y", &c.eye.y()},
                 {"z", &c.eye.z()},
                 {"tx", &c.target.x()},
                 {"ty", &c.target.y()},
                 {"tz", &c.target.z()}});
  }
  if (colon != std::string_view::npos) {
    std::string_view rest = text.substr(colon + 1);
    std::vector<std::string_view> seen;
    while (true) {
      const auto comma = rest.find(',');
      const std::string_view item = rest.substr(0, comma);
      const auto eq = item.find('=');
      const std::string_view key = item.substr(0, eq);
      const auto it = keys.find(key);
      if (eq == std::string_view::npos || it == keys.end()) {
        std::string known;
        for (const auto& [k, field] : keys) known += (known.empty() ? "" : ", ") + std::string(k);
        throw std::invalid_argument("camera " + std::string(name) + ": unknown item '" +
                                    std::string(item) + "' (keys: " + known + ")");
      }
      for (std::string_view s : seen) {
        if (s == key) {
          throw std::invalid_argument("camera " + std::string(name) + ": '" + std::string(key) +
                                      "' given twice");
        }
      }
      seen.push_back(key);
      *it->second = ParseNumber(item.substr(eq + 1), "camera " + std::string(key));
      if (comma == std::string_view::npos) break;
      rest = rest.substr(comma + 1);
    }
  }
  c.Validate();
  return c;
}

std::string FormatCamera(const Camera& c) {
  std::string out(CameraModeName(c.mode));
  switch (c.mode) {
    case CameraMode::kFollow:
    case CameraMode::kOrbit:
      out += ":az=" + Number(c.azimuth_deg) + ",el=" + Number(c.elevation_deg) +
             ",dist=" + Number(c.distance_m);
      break;
    case CameraMode::kTop:
      out += ":dist=" + Number(c.distance_m);
      break;
    case CameraMode::kFixed:
      out += ":x=" + Number(c.eye.x()) + ",y=" + Number(c.eye.y()) + ",z=" + Number(c.eye.z()) +
             ",tx=" + Number(c.target.x()) + ",ty=" + Number(c.target.y()) +
             ",tz=" + Number(c.target.z());
      break;
  }
  return out + ",fov=" + Number(c.fov_deg);
}

CameraView ViewOf(const Camera& camera, const SegmentPose& body) {
  CameraView v;
  v.fov_deg = camera.fov_deg;
  switch (camera.mode) {
    case CameraMode::kFixed:
      v.eye = camera.eye;
      v.target = camera.target;
      break;
    case CameraMode::kTop:
      v.target = body.position;
      v.eye = body.position + Vector3d(0.0, 0.0, camera.distance_m);
      v.up = Vector3d::UnitY();
      break;
    case CameraMode::kFollow:
    case CameraMode::kOrbit: {
      double az = DegToRad(camera.azimuth_deg);
      if (camera.mode == CameraMode::kFollow) az += AttitudeOf(body.orientation).yaw;
      const double el = DegToRad(camera.elevation_deg);
      v.target = body.position;
      v.eye =
          body.position + camera.distance_m * Vector3d(std::cos(el) * std::cos(az),
                                                       std::cos(el) * std::sin(az), std::sin(el));
      break;
    }
  }
  return v;
}

Eigen::Matrix4d ViewMatrix(const CameraView& view) {
  // gluLookAt: rows are the eye's right, up and backward axes.
  const Vector3d f = (view.target - view.eye).normalized();
  const Vector3d s = f.cross(view.up).normalized();
  const Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(view.eye);
  m(1, 3) = -u.dot(view.eye);
  m(2, 3) = f.dot(view.eye);
  return m;
}

Eigen::Matrix4d ProjectionMatrix(const CameraView& view, FrameSize size, double near_m,
                                 double far_m) {
  // gluPerspective.
  const double f = 1.0 / std::tan(0.5 * DegToRad(view.fov_deg));
  const double aspect = static_cast<double>(size.width) / size.height;
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (far_m + near_m) / (near_m - far_m);
  m(2, 3) = 2.0 * far_m * near_m / (near_m - far_m);
  m(3, 2) = -1.0;
  return m;
}

std::optional<Eigen::Vector2d> ProjectToPixel(const CameraView& view, FrameSize size,
                                              const Vector3d& world) {
  const Eigen::Vector4d clip =
      ProjectionMatrix(view, size) * ViewMatrix(view) * world.homogeneous();
  if (clip.w() <= 0.0) return std::nullopt;
  const double x_ndc = clip.x() / clip.w();
  const double y_ndc = clip.y() / clip.w();
  return Eigen::Vector2d(0.5 * (x_ndc + 1.0) * size.width, 0.5 * (1.0 - y_ndc) * size.height);
}

}  // namespace hexapod::render
