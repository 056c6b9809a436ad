#pragma once
// What one picture shows, as plain data taken from a simulation: the robot's parts and their
// controllers, the feet and their forces, an optional ghost of the target pose, the walked
// trail and the terrain. A render thread draws a copy; nothing in a Scene points into the
// simulation.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "sim/engine/simulation.hpp"
#include "sim/physics/robot_pose.hpp"
#include "sim/physics/terrain.hpp"
#include "sim/render/palette.hpp"

namespace hexapod::render {

/// The body positions a robot walked through, thinned to one point per `spacing_m` and capped
/// at `max_points` (the oldest go first). Fixed memory: Add() never allocates after the
/// constructor. Owned by the thread that steps the simulation.
class Trail {
 public:
  explicit Trail(double spacing_m = 0.05, std::size_t max_points = 600);
  /// Keeps `position` when it lies at least `spacing_m` from the last kept point.
  void Add(const Eigen::Vector3d& position);
  void Clear();
  std::size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// The kept points, oldest first (replaces `out`'s contents).
  void CopyTo(std::vector<Eigen::Vector3d>& out) const;

 private:
  double spacing_m_;
  std::vector<Eigen::Vector3d> ring_;
  std::size_t head_ = 0;  ///< index of the oldest point
  std::size_t count_ = 0;
};

/// One foot: where its tip is, the ground force on it (world frame, N) and whether it touches.
struct SceneFoot {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  bool contact = false;
};

/// One picture's content. Plain data: copying it copies ≈ 5 kB plus the trail's points and
/// shares the (immutable) terrain.
struct Scene {
  double t_s = 0.0;
  std::int64_t steps = 0;
  RobotPose robot;
  /// The controller kind of each joint (index as in RobotPose::segments).
  std::array<ControllerKind, kJointCount> controller{};
  std::array<SceneFoot, kLegCount> feet{};
  /// The pose the joints are driven toward (the body where it is), when asked for.
  std::optional<RobotPose> ghost;
  /// Walked body positions, oldest first.
  std::vector<Eigen::Vector3d> trail;
  /// The ground; null means the flat plane z = 0.
  std::shared_ptr<const TerrainGeometry> terrain;
};

struct SceneOptions {
  bool ghost = false;  ///< include the target pose
  bool trail = true;   ///< include the trail (when one is given)
};

/// The scene of `sim`'s current step. Pure: reads the simulation, never changes it. `trail`
/// and `terrain` may be null (no trail; flat ground). Call it on the simulation's thread.
Scene ExtractScene(const Simulation& sim, const SceneOptions& options = {},
                   const Trail* trail = nullptr,
                   std::shared_ptr<const TerrainGeometry> terrain = nullptr);

/// Follows one simulation for its pictures: keeps the walked trail and one shared copy of its
/// terrain, and extracts scenes. Owned and used by the simulation's thread; the scenes it makes
/// may go to any thread.
class SceneSource {
 public:
  explicit SceneSource(const Simulation& sim, Trail trail = Trail());
  /// Extends the trail; call after every step (cheap: a distance check, no allocation).
  void Observe(const Simulation& sim);
  /// The current scene (ExtractScene with this source's trail and terrain). If the simulation's
  /// terrain changed since the last call, the new one is shared from now on.
  Scene Extract(const Simulation& sim, const SceneOptions& options = {});
  /// Forgets the trail (after a reset or a new simulation).
  void ClearTrail() { trail_.Clear(); }
  const Trail& trail() const { return trail_; }

 private:
  Trail trail_;
  std::shared_ptr<const TerrainGeometry> terrain_;  // null for flat ground
};

/// A shared copy of a simulation's terrain, or null when it is flat.
std::shared_ptr<const TerrainGeometry> ShareTerrain(const Simulation& sim);

}  // namespace hexapod::render
