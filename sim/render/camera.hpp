#pragma once
// Cameras and frame sizes: where a picture is seen from, as pure math (no GL), so that tests and
// clients can project world points to pixels exactly as the renderer does.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <string_view>

#include "sim/model/robot_spec.hpp"

namespace hexapod::render {

/// Width × height of a frame in pixels.
struct FrameSize {
  int width = 640;
  int height = 480;
  bool operator==(const FrameSize&) const = default;
};
inline constexpr FrameSize kMaxFrameSize{1280, 720};
inline constexpr int kMinFrameSide = 16;

/// Throws std::invalid_argument unless 16 <= width <= 1280 and 16 <= height <= 720.
void ValidateFrameSize(FrameSize size);
/// "640x480" → {640, 480}, validated. Throws std::invalid_argument naming the text.
FrameSize ParseFrameSize(std::string_view text);
std::string FormatFrameSize(FrameSize size);  ///< "640x480"

enum class CameraMode {
  kFollow,  ///< behind the robot, turning with its heading (azimuth relative to it)
  kOrbit,   ///< around the robot at a fixed world azimuth, elevation and distance
  kFixed,   ///< a fixed eye looking at a fixed point
  kTop,     ///< straight down on the robot, +Y (the walking direction) up in the picture
};
std::string_view CameraModeName(CameraMode mode);

/// A camera. Azimuth is measured from +X toward +Y (follow: from the robot's heading turned the
/// same way, so −60° puts the eye behind and to the right of a robot walking along +Y).
struct Camera {
  CameraMode mode = CameraMode::kFollow;
  double azimuth_deg = -60.0;           ///< follow, orbit: direction from the robot to the eye
  double elevation_deg = 26.0;          ///< follow, orbit: eye above the horizontal, in (−89, 89)
  double distance_m = 2.8;              ///< follow, orbit, top: eye to the robot's body centre
  Eigen::Vector3d eye{3.5, -2.0, 1.8};  ///< fixed: eye position (m)
  Eigen::Vector3d target{0.0, 1.0, 0.15};  ///< fixed: the point looked at (m)
  double fov_deg = 45.0;                   ///< vertical field of view

  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// "follow", "orbit", "fixed", "top", each optionally followed by ":KEY=VALUE,...":
/// follow and orbit take az, el, dist (degrees, degrees, metres) and fov; top takes dist and fov;
/// fixed takes x, y, z (eye), tx, ty, tz (target) and fov. Keys left out keep Camera's defaults
/// (top: dist 3.5). Throws std::invalid_argument naming the problem.
Camera ParseCamera(std::string_view text);
/// The canonical text of a camera (every key of its mode); parsing it gives it back.
std::string FormatCamera(const Camera& camera);

/// Where a camera looks from for one robot pose: eye, target, up and field of view.
struct CameraView {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();
  Eigen::Vector3d target = Eigen::Vector3d::UnitY();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double fov_deg = 45.0;
};
/// The view of `camera` for a robot whose body is at `body` (follow, orbit and top follow it).
CameraView ViewOf(const Camera& camera, const SegmentPose& body);

/// Clipping planes of every view (m).
inline constexpr double kNearM = 0.1;
inline constexpr double kFarM = 100.0;

/// OpenGL's look-at matrix of a view (world → eye), column-major as glLoadMatrixd wants it.
Eigen::Matrix4d ViewMatrix(const CameraView& view);
/// OpenGL's perspective matrix for a view at a frame size (eye → clip). Other clipping planes
/// change only the depths: every point lands on the same pixel.
Eigen::Matrix4d ProjectionMatrix(const CameraView& view, FrameSize size, double near_m = kNearM,
                                 double far_m = kFarM);
/// Where a world point lands in a frame: x from the left, y from the top, in pixels (pixel
/// (i, j) covers [i, i+1) × [j, j+1)). nullopt for a point behind the eye.
std::optional<Eigen::Vector2d> ProjectToPixel(const CameraView& view, FrameSize size,
                                              const Eigen::Vector3d& world);

}  // namespace hexapod::render
