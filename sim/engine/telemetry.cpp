#include "sim/engine/telemetry.hpp"

#include <cmath>
#include <numbers>

namespace hexapod {
namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
constexpr int kPeriodsKept = 6;
constexpr double kTrackEvery_s = 0.1;
}  // namespace

LiveMeter::LiveMeter(const Scenario& scenario, double speed_window_s)
    : window_s_(speed_window_s), fall_arm_clear_s_(MetricsOptionsFor(scenario).fall_arm_clear_s) {}

void LiveMeter::Add(const Simulation& sim) {
  const auto& s = sim.sensors();
  const double t = sim.time_s();
  const double y = s.body_position.y();
  if (!start_y_) start_y_ = y;
  metrics_.distance_m = y - *start_y_;

  // Speed over a sliding window of coarse samples: memory stays window / 0.1 s entries.
  if (t >= next_track_t_) {
    track_.emplace_back(t, y);
    next_track_t_ = t + kTrackEvery_s;
    while (track_.size() > 2 && track_.back().first - track_[1].first >= window_s_) {
      track_.pop_front();
    }
    const auto& [t0, y0] = track_.front();
    const double span = t - t0;
    if (span >= 0.5 * window_s_) metrics_.speed_m_per_min = (y - y0) / span * 60.0;
  }

  // Step cycle from leg 0's stance onsets (the phase machine, not raw contact: no chatter).
  const bool stance = sim.walking() && sim.phase(0) == LegPhase::kStance;
  if (sim.walking() && stance && !was_stance_) {
    if (last_touchdown_s_) {
      periods_.push_back(t - *last_touchdown_s_);
      if (periods_.size() > kPeriodsKept) periods_.pop_front();
      double sum = 0.0;
      for (double p : periods_) sum += p;
      metrics_.cycle_period_s = sum / static_cast<double>(periods_.size());
    }
    last_touchdown_s_ = t;
  }
  was_stance_ = stance;

  // Falls count once the body has been clear long enough (a run from lying starts on it).
  if (s.body_ground_contact) {
    clear_since_s_ = -1.0;
    if (armed_ && !metrics_.fallen) {
      metrics_.fallen = true;
      metrics_.fall_time_s = t;
    }
  } else {
    if (clear_since_s_ < 0) clear_since_s_ = t;
    if (t - clear_since_s_ >= fall_arm_clear_s_) armed_ = true;
  }
}

TelemetrySnapshot TakeSnapshot(const Simulation& sim, const LiveMetrics& metrics) {
  TelemetrySnapshot snap;
  const auto& s = sim.sensors();
  snap.t_s = sim.time_s();
  snap.steps = sim.steps();
  for (int i = 0; i < 3; ++i) snap.body_position_m[i] = s.body_position[i];
  snap.body_rpy_deg = {s.body_attitude.roll * kDeg, s.body_attitude.pitch * kDeg,
                       s.body_attitude.yaw * kDeg};
  const auto& controllers = sim.controllers();
  for (int j = 0; j < kJointCount; ++j) {
    snap.angle_deg[j] = s.angle[j] * kDeg;
    snap.target_deg[j] = sim.targets()[j] * kDeg;
    snap.torque_nm[j] = s.applied_torque[j];
    snap.controller[j] = controllers.at(j).Kind();
  }
  for (int leg = 0; leg < kLegCount; ++leg) {
    snap.foot_fz_n[leg] = s.foot_force[leg].z();
    snap.contact[leg] = s.foot_contact[leg];
    snap.phase[leg] = sim.walking() ? LegPhaseName(sim.phase(leg)) : std::string_view("stand");
  }
  snap.metrics = metrics;
  return snap;
}

}  // namespace hexapod
