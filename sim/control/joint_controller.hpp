#pragma once
// The joint controller interface (SPEC §4): one controller per joint, any kind, swappable.

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string_view>

#include "sim/model/robot_spec.hpp"
#include "sim/physics/sensors.hpp"

namespace hexapod {

/// What a controller of one joint of leg i sees each step: that leg's joints and foot force.
struct JointInput {
  std::array<double, kJointsPerLeg> leg_angle{};         ///< hip1, hip2, knee (rad)
  std::array<double, kJointsPerLeg> leg_rate{};          ///< their rates (rad/s)
  Eigen::Vector3d foot_force = Eigen::Vector3d::Zero();  ///< world frame (N)
  double target = 0.0;                                   ///< this joint's target angle (rad)
  double dt_s = 0.005;                                   ///< time step
  int leg = 0;
  JointKind kind = JointKind::kHip1;

  double Angle() const { return leg_angle[static_cast<int>(kind)]; }
};

/// The leg-level part of the input of every joint of `leg` (angles, rates, foot force, dt) from a
/// step's sensors; the caller sets kind and target.
JointInput LegInput(const SensorFrame& sensors, int leg, double dt_s);

/// Maps a JointInput to a torque. Implementations are pure computations over their own state:
/// no I/O, no allocation and no exceptions in Update().
class JointController {
 public:
  virtual ~JointController() = default;
  /// Torque (N·m) to apply during this step.
  virtual double Update(const JointInput& in) = 0;
  /// Forget all history (integral, previous error), as at the start of a run.
  virtual void Reset() = 0;
  /// Registry name of the kind: "pid", "lcnn", ...
  virtual std::string_view Kind() const = 0;
  virtual std::unique_ptr<JointController> Clone() const = 0;
};

}  // namespace hexapod
