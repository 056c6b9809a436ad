#pragma once
// What a live view needs of one step: a small copyable snapshot, and running gait figures that
// cost O(1) memory however long a session walks (MetricsAccumulator keeps every step; a session
// that walks for hours cannot).

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string_view>

#include "sim/engine/simulation.hpp"

namespace hexapod {

/// Running figures of a walk, updated step by step in constant memory.
struct LiveMetrics {
  double distance_m = 0.0;       ///< +Y displacement of the body since the start
  double speed_m_per_min = 0.0;  ///< over the last `window` seconds (0 until one has passed)
  double cycle_period_s = 0.0;   ///< mean of the last few leg-0 touchdown intervals (0: none yet)
  bool fallen = false;           ///< the body touched the ground once armed (see LiveMeter)
  std::optional<double> fall_time_s;
};

/// Feeds LiveMetrics from a simulation, one Add() per step. Owned by the stepping thread.
class LiveMeter {
 public:
  /// `speed_window_s`: the speed is measured over this much simulated time.
  explicit LiveMeter(const Scenario& scenario, double speed_window_s = 10.0);
  void Add(const Simulation& sim);
  const LiveMetrics& metrics() const { return metrics_; }

 private:
  double window_s_;
  double fall_arm_clear_s_;
  double clear_since_s_ = -1.0;  ///< body clear of the ground since (−1: touching)
  bool armed_ = false;
  std::optional<double> start_y_;
  std::deque<std::pair<double, double>> track_;  ///< (t, y) every 0.1 s over the window
  double next_track_t_ = 0.0;
  bool was_stance_ = true;
  std::optional<double> last_touchdown_s_;
  std::deque<double> periods_;
  LiveMetrics metrics_;
};

/// One step of a simulation, as streamed to watchers. Plain data, cheap to copy.
struct TelemetrySnapshot {
  double t_s = 0.0;
  std::int64_t steps = 0;
  std::array<double, 3> body_position_m{};
  std::array<double, 3> body_rpy_deg{};  ///< roll, pitch, yaw
  std::array<double, kJointCount> angle_deg{};
  std::array<double, kJointCount> target_deg{};
  std::array<double, kJointCount> torque_nm{};
  /// Registry kind of each joint's controller ("pid", "lcnn"); views of static names.
  std::array<std::string_view, kJointCount> controller{};
  std::array<double, kLegCount> foot_fz_n{};
  std::array<bool, kLegCount> contact{};
  /// "stance" or "swing" while walking; "stand" while holding the start pose.
  std::array<std::string_view, kLegCount> phase{};
  LiveMetrics metrics;
};

TelemetrySnapshot TakeSnapshot(const Simulation& sim, const LiveMetrics& metrics);

}  // namespace hexapod
