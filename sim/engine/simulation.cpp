#include "sim/engine/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace hexapod {

std::string_view StartPoseName(StartPose start) {
  return start == StartPose::kStand ? "stand" : "lying";
}

double Scenario::StandSeconds() const {
  if (stand_s >= 0.0) return stand_s;
  return start == StartPose::kStand ? 0.5 : 3.0;
}

void Scenario::Validate() const {
  robot.Validate();
  physics.Validate();
  terrain.Validate();
  gait.Validate();
  if (!std::isfinite(stand_s)) throw std::invalid_argument("stand_s must be finite");
  if (!(max_segment_speed > 0.0) || !(max_segment_spin > 0.0)) {
    throw std::invalid_argument("divergence limits must be positive");
  }
}

InitialPose MakeInitialPose(const Scenario& s) {
  InitialPose pose;
  pose.rest_on_ground = true;
  for (auto& leg : pose.legs) {
    if (s.start == StartPose::kStand) {
      leg = {DegToRad(s.gait.stance_start.hip1_deg), DegToRad(s.gait.stance_start.hip2_deg),
             DegToRad(s.gait.stance_start.knee_deg)};
    } else {
      leg = {0.0, 0.0, DegToRad(90.0)};
    }
  }
  return pose;
}

Simulation::Simulation(const Scenario& scenario)
    : scenario_((scenario.Validate(), scenario)),
      world_(scenario.robot, scenario.physics, MakeInitialPose(scenario), scenario.terrain),
      controllers_(PresetGains(scenario.preset)),
      gait_(scenario.robot, scenario.gait) {
  world_.ReadSensors(sensors_);
  gait_.HoldStanceStart(targets_);
}

bool Simulation::walking() const { return scenario_.walk && time_s_ >= scenario_.StandSeconds(); }

LegPhase Simulation::phase(int leg) const {
  return walking() ? gait_.phase(leg) : LegPhase::kStance;
}

bool Simulation::Step() {
  if (divergence_) return false;
  // 1. Switch: controller swaps and gain changes queued since the last step.
  controllers_.ApplyPending();
  // 2. Plan: targets from the gait (or the stand-up pose), from the last step's sensors.
  if (walking()) {
    gait_.Update(sensors_, targets_);
  } else {
    gait_.HoldStanceStart(targets_);
  }
  // 3. Control and actuate.
  ComputeTorques();
  world_.SetJointTorques(torques_);
  // 4. Physics: collide and integrate one dt.
  const auto t0 = std::chrono::steady_clock::now();
  world_.Step();
  physics_wall_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // 5. Sense and watch.
  world_.ReadSensors(sensors_);
  ++steps_;
  time_s_ = static_cast<double>(steps_) * scenario_.physics.dt_s;  // no drift from summing dt
  Watch();
  return !divergence_;
}

void Simulation::ComputeTorques() {
  for (int leg = 0; leg < kLegCount; ++leg) {
    JointInput in = LegInput(sensors_, leg, scenario_.physics.dt_s);
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const int joint = leg * kJointsPerLeg + j;
      in.kind = static_cast<JointKind>(j);
      in.target = targets_[joint];
      torques_[joint] = controllers_.at(joint).Update(in);
    }
  }
}

void Simulation::Watch() {
  // A controller that outputs NaN would poison the solver: catch it at its source.
  for (int j = 0; j < kJointCount; ++j) {
    if (!std::isfinite(torques_[j])) {
      divergence_ = Divergence{time_s_, JointName(j) + " controller produced a non-finite torque"};
      return;
    }
  }
  const double speed = sensors_.max_segment_speed;
  const double spin = sensors_.max_segment_spin;
  if (!std::isfinite(speed) || !std::isfinite(spin) || !sensors_.center_of_mass.allFinite()) {
    divergence_ = Divergence{time_s_, "the physics produced NaN (the simulation blew up)"};
  } else if (speed > scenario_.max_segment_speed) {
    divergence_ =
        Divergence{time_s_, "a segment moved at " + std::to_string(speed) + " m/s (limit " +
                                std::to_string(scenario_.max_segment_speed) + ")"};
  } else if (spin > scenario_.max_segment_spin) {
    divergence_ =
        Divergence{time_s_, "a segment spun at " + std::to_string(spin) + " rad/s (limit " +
                                std::to_string(scenario_.max_segment_spin) + ")"};
  }
}

MetricsSample Simulation::Sample() const {
  MetricsSample m;
  m.t_s = time_s_;
  m.body_x_m = sensors_.body_position.x();
  m.body_y_m = sensors_.body_position.y();
  m.body_z_m = sensors_.body_position.z();
  const Attitude& a = sensors_.body_attitude;
  m.roll_rad = a.roll;
  m.pitch_rad = a.pitch;
  m.yaw_rad = a.yaw;
  m.tilt_rad = a.tilt;
  for (int leg = 0; leg < kLegCount; ++leg) {
    m.contact[leg] = sensors_.foot_contact[leg];
    m.foot_fz_n[leg] = sensors_.foot_force[leg].z();
  }
  for (int j = 0; j < kJointCount; ++j) {
    m.sum_abs_torque_nm += std::abs(sensors_.applied_torque[j]);
    m.sum_abs_power_w += std::abs(sensors_.applied_torque[j] * sensors_.rate[j]);
  }
  m.body_ground_contact = sensors_.body_ground_contact;
  return m;
}

MetricsOptions MetricsOptionsFor(const Scenario& scenario) {
  MetricsOptions options;
  options.fall_arm_clear_s = scenario.start == StartPose::kLying ? 0.5 : 0.0;
  return options;
}

GaitMetrics RunWalk(Simulation& sim, double seconds,
                    const std::function<void(const Simulation&)>& each_step) {
  const auto total_steps =
      static_cast<std::int64_t>(std::llround(seconds / sim.scenario().physics.dt_s));
  MetricsAccumulator metrics(MetricsOptionsFor(sim.scenario()));
  metrics.Reserve(static_cast<std::size_t>(std::max<std::int64_t>(total_steps - sim.steps(), 0)) +
                  1);
  metrics.Add(sim.Sample());
  while (sim.steps() < total_steps && sim.Step()) {
    metrics.Add(sim.Sample());
    if (each_step) each_step(sim);
  }
  return metrics.Compute();
}

}  // namespace hexapod
