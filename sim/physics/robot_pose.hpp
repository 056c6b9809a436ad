#pragma once
// Where the robot's rigid parts are and what shape they have: what a picture needs of the
// physics, as plain data (no ODE types).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "sim/model/robot_spec.hpp"

namespace hexapod {

enum class ShapeKind { kBox, kCylinder, kCapsule };

/// A solid in its own frame, centred on the frame's origin. Cylinders and capsules run along
/// local Z.
struct Shape {
  ShapeKind kind = ShapeKind::kCylinder;
  double radius_m = 0.0;  ///< cylinder, capsule
  double length_m = 0.0;  ///< cylinder: its height; capsule: end to end, caps included
  Eigen::Vector3d box_m = Eigen::Vector3d::Zero();  ///< box: full side lengths along x, y, z
};

/// One rigid part: its world pose (centre and orientation) and its shape.
struct Solid {
  SegmentPose pose;
  Shape shape;
};

/// The whole robot at one instant, world frame. `segments[j]` is the segment joint j turns
/// (hip1 → coxa, hip2 → femur, knee → tibia), so a segment's colour can follow its joint.
/// Plain data (≈ 2 kB), cheap to copy.
struct RobotPose {
  Solid body;
  std::array<Solid, kJointCount> segments{};
};

/// The shapes of the body and of each segment, as the physics builds them (the body a vertical
/// cylinder, the coxa a cylinder, femur and tibia capsules), with every pose at the origin.
RobotPose RobotShapes(const RobotSpec& robot);

/// Forward kinematics of the whole robot: the body at `body`, every joint at `angles` (radians,
/// user convention). What the physics reports for a robot whose hinges read exactly `angles`.
RobotPose PoseFromJointAngles(const RobotSpec& robot, const SegmentPose& body,
                              const std::array<double, kJointCount>& angles);

}  // namespace hexapod
