#pragma once
// What the robot senses each step (SPEC §3), as read from the physics world.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "sim/model/robot_spec.hpp"

namespace hexapod {

/// Body attitude for a robot walking along +Y: R = Rz(yaw)·Rx(pitch)·Ry(roll).
/// yaw > 0 turns left, pitch > 0 raises the front, roll > 0 lowers the right side.
struct Attitude {
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
  double tilt = 0.0;  ///< angle between the body's up axis and world up
};
Attitude AttitudeOf(const Eigen::Quaterniond& orientation);

/// One step's sensor readings. World frame, SI units, radians.
struct SensorFrame {
  std::array<double, kJointCount> angle{};           ///< user-convention joint angles
  std::array<double, kJointCount> rate{};            ///< joint angular rates (rad/s)
  std::array<double, kJointCount> applied_torque{};  ///< torque applied during the last step
  /// Force the ground exerted on each tibia during the last step, summed over its contacts.
  std::array<Eigen::Vector3d, kLegCount> foot_force{};
  std::array<bool, kLegCount> foot_contact{};  ///< foot_force.z() above the contact threshold
  std::array<Eigen::Vector3d, kLegCount> foot_position{};  ///< tibia tip, world frame
  Eigen::Vector3d body_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond body_orientation = Eigen::Quaterniond::Identity();
  Attitude body_attitude;  ///< body_orientation as roll, pitch, yaw and tilt
  Eigen::Vector3d body_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d body_angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d center_of_mass = Eigen::Vector3d::Zero();  ///< whole robot
  /// Largest linear and angular speed of any segment: the divergence watch reads these.
  double max_segment_speed = 0.0;
  double max_segment_spin = 0.0;
  bool body_ground_contact = false;  ///< the body disc touched ground or terrain (a fall)
};

}  // namespace hexapod
