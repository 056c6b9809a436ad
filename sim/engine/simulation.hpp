#pragma once
// The simulation step as a short named pipeline (cf. MuJoCo's mj_step): the Scenario is the
// immutable model of a run, Simulation holds its evolving state.

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "sim/control/controller_set.hpp"
#include "sim/engine/metrics.hpp"
#include "sim/gait/tripod_gait.hpp"
#include "sim/physics/hexapod_world.hpp"

namespace hexapod {

enum class StartPose {
  kStand,  ///< feet on the ground in the stance START pose
  kLying,  ///< body on the ground, legs stretched out sideways (Hip-2 0°, knee 90°)
};
std::string_view StartPoseName(StartPose start);

/// Everything that defines a run. Same scenario + same build → same numbers.
struct Scenario {
  RobotSpec robot;
  PhysicsConfig physics;
  /// The ground: flat (the plane z = 0) by default; terrain keeps a flat start zone.
  TerrainSpec terrain;
  GaitParams gait;
  std::string preset = "default";
  StartPose start = StartPose::kStand;
  /// Seconds of holding the stance START pose before walking (stand-up); negative picks
  /// 0.5 s from standing and 3 s from lying.
  double stand_s = -1.0;
  bool walk = true;  ///< false: hold the stance START pose for the whole run
  /// Divergence watch: any segment faster than this stops the run.
  double max_segment_speed = 50.0;  ///< m/s
  double max_segment_spin = 500.0;  ///< rad/s

  double StandSeconds() const;
  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Why a run stopped early.
struct Divergence {
  double t_s = 0.0;
  std::string reason;
};

/// One robot in one world. Owned and stepped by one thread; not copyable.
class Simulation {
 public:
  explicit Simulation(const Scenario& scenario);

  /// One step: apply queued controller swaps → gait targets → controllers → torques → physics →
  /// sensors → divergence watch. Returns false (and does nothing more) once diverged.
  bool Step();

  const Scenario& scenario() const { return scenario_; }
  double time_s() const { return time_s_; }
  std::int64_t steps() const { return steps_; }
  const SensorFrame& sensors() const { return sensors_; }
  /// World pose and shape of the body and every segment now (for pictures); reads the physics.
  RobotPose Pose() const { return world_.Pose(); }
  /// The ground this run walks on (boxes, height samples).
  const TerrainGeometry& terrain() const { return world_.terrain(); }
  const std::array<double, kJointCount>& targets() const { return targets_; }
  LegPhase phase(int leg) const;
  bool walking() const;
  const std::optional<Divergence>& divergence() const { return divergence_; }

  ControllerSet& controllers() { return controllers_; }
  const ControllerSet& controllers() const { return controllers_; }
  TripodGait& gait() { return gait_; }
  const TripodGait& gait() const { return gait_; }

  /// The metrics inputs of the current step.
  MetricsSample Sample() const;
  /// Wall-clock seconds spent inside the physics step (collide + solve), for the benchmark.
  double physics_wall_s() const { return physics_wall_s_; }

 private:
  void ComputeTorques();
  void Watch();

  Scenario scenario_;
  HexapodWorld world_;
  ControllerSet controllers_;
  TripodGait gait_;
  SensorFrame sensors_;
  std::array<double, kJointCount> targets_{};
  std::array<double, kJointCount> torques_{};
  double time_s_ = 0.0;
  std::int64_t steps_ = 0;
  std::optional<Divergence> divergence_;
  double physics_wall_s_ = 0.0;
};

/// The stance START pose on every leg, or the lying pose, as the world's initial pose.
InitialPose MakeInitialPose(const Scenario& scenario);

/// Metrics settings that fit the scenario: from lying, falls count once the body is up.
MetricsOptions MetricsOptionsFor(const Scenario& scenario);

/// The walk loop every command shares: steps `sim` until `seconds` of simulated time have passed
/// (or it diverges), with the metrics of every step from the current one on; `each_step` runs
/// after every step (recording, progress, traces).
GaitMetrics RunWalk(Simulation& sim, double seconds,
                    const std::function<void(const Simulation&)>& each_step = {});

}  // namespace hexapod
