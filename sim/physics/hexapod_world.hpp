#pragma once
// The ODE world with its ground (plane or terrain) and the hexapod in it: the only place that
// touches ODE.

#include <array>
#include <memory>

#include "sim/model/robot_spec.hpp"
#include "sim/physics/physics_config.hpp"
#include "sim/physics/robot_pose.hpp"
#include "sim/physics/sensors.hpp"
#include "sim/physics/terrain.hpp"

namespace hexapod {

/// How the robot starts: body pose and every leg's joint angles.
struct InitialPose {
  Eigen::Vector3d body_position{0.0, 0.0, 0.3};
  std::array<LegAngles, kLegCount> legs{};
  /// When set, body_position.z() is replaced by the height at which the lowest robot point
  /// rests just on z = 0 (terrain keeps its start zone around the origin at z = 0).
  bool rest_on_ground = true;
};

/// Calls dInitODE2 once per process and dAllocateODEDataForThread once per calling thread.
/// Every constructor of HexapodWorld calls it; call it yourself before any other ODE use.
void EnsureOdeForThisThread();

/// An ODE world holding the ground (the plane z = 0, or terrain) and one hexapod driven by hinge
/// torques only. Owned and used by one thread at a time. Joint zeros are the reference pose of
/// SPEC §2. The environment's geoms sit in their own space, the robot's in another; only
/// robot–environment pairs are collided. Every environment geom is "ground": the body disc
/// touching any of them is body_ground_contact, a tibia touching any gives foot force.
class HexapodWorld {
 public:
  /// Throws std::invalid_argument naming the first bad field of robot, config or terrain.
  HexapodWorld(const RobotSpec& robot, const PhysicsConfig& config, const InitialPose& pose,
               const TerrainSpec& terrain = {});
  ~HexapodWorld();
  HexapodWorld(const HexapodWorld&) = delete;
  HexapodWorld& operator=(const HexapodWorld&) = delete;

  /// Torques (N·m, user convention) to apply during the next Step().
  void SetJointTorques(const std::array<double, kJointCount>& torques);
  /// Collide, advance by dt, gather contact feedback. Never throws, never allocates.
  void Step();
  /// Reads every sensor of SPEC §3 after the last Step().
  void ReadSensors(SensorFrame& out) const;
  /// World pose and shape of the body and every segment now (for pictures).
  RobotPose Pose() const;

  const RobotSpec& robot() const;
  const PhysicsConfig& config() const;
  /// The generated terrain this world was built with (boxes, height samples).
  const TerrainGeometry& terrain() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hexapod
