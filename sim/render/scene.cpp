#include "sim/render/scene.hpp"

#include <stdexcept>
#include <utility>

namespace hexapod::render {

Trail::Trail(double spacing_m, std::size_t max_points) : spacing_m_(spacing_m) {
  if (!(spacing_m >= 0.0) || max_points < 2) {
    throw std::invalid_argument("trail: spacing must be >= 0 and at least 2 points kept");
  }
  ring_.resize(max_points);
}

void Trail::Add(const Eigen::Vector3d& position) {
  if (!position.allFinite()) return;  // a diverged step must not poison the picture
  if (count_ > 0) {
    const Eigen::Vector3d& last = ring_[(head_ + count_ - 1) % ring_.size()];
    if ((position - last).norm() < spacing_m_) return;
  }
  if (count_ < ring_.size()) {
    ring_[(head_ + count_++) % ring_.size()] = position;
  } else {
    ring_[head_] = position;  // overwrite the oldest
    head_ = (head_ + 1) % ring_.size();
  }
}

void Trail::Clear() {
  head_ = 0;
  count_ = 0;
}

void Trail::CopyTo(std::vector<Eigen::Vector3d>& out) const {
  out.resize(count_);
  for (std::size_t i = 0; i < count_; ++i) out[i] = ring_[(head_ + i) % ring_.size()];
}

Scene ExtractScene(const Simulation& sim, const SceneOptions& options, const Trail* trail,
                   std::shared_ptr<const TerrainGeometry> terrain) {
  Scene scene;
  scene.t_s = sim.time_s();
  scene.steps = sim.steps();
  scene.robot = sim.Pose();
  for (int j = 0; j < kJointCount; ++j) {
    scene.controller[j] = ControllerKindOf(sim.controllers().at(j).Kind());
  }
  const SensorFrame& s = sim.sensors();
  for (int leg = 0; leg < kLegCount; ++leg) {
    scene.feet[leg] = {s.foot_position[leg], s.foot_force[leg], s.foot_contact[leg]};
  }
  if (options.ghost) {
    scene.ghost = PoseFromJointAngles(sim.scenario().robot, scene.robot.body.pose, sim.targets());
  }
  if (options.trail && trail != nullptr) trail->CopyTo(scene.trail);
  scene.terrain = std::move(terrain);
  return scene;
}

std::shared_ptr<const TerrainGeometry> ShareTerrain(const Simulation& sim) {
  if (sim.terrain().spec.kind == TerrainKind::kFlat) return nullptr;
  return std::make_shared<const TerrainGeometry>(sim.terrain());
}

SceneSource::SceneSource(const Simulation& sim, Trail trail)
    : trail_(std::move(trail)), terrain_(ShareTerrain(sim)) {
  trail_.Add(sim.sensors().body_position);
}

void SceneSource::Observe(const Simulation& sim) { trail_.Add(sim.sensors().body_position); }

Scene SceneSource::Extract(const Simulation& sim, const SceneOptions& options) {
  // A comparison of two small specs: cheap enough for every frame.
  const TerrainSpec& spec = sim.terrain().spec;
  const bool flat = spec.kind == TerrainKind::kFlat;
  if (flat != (terrain_ == nullptr) || (terrain_ && !(terrain_->spec == spec))) {
    terrain_ = ShareTerrain(sim);
  }
  return ExtractScene(sim, options, &trail_, terrain_);
}

}  // namespace hexapod::render
