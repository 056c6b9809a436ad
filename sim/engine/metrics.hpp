#pragma once
// Gait metrics of SPEC §9, computed from a per-step trajectory. Pure: it sees samples, never the
// physics, so synthetic trajectories can test it.

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "sim/model/robot_spec.hpp"

namespace hexapod {

/// What the metrics need of one simulation step.
struct MetricsSample {
  double t_s = 0.0;
  double body_x_m = 0.0, body_y_m = 0.0, body_z_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
  double tilt_rad = 0.0;  ///< angle of the body's up axis from world up
  std::array<bool, kLegCount> contact{};
  std::array<double, kLegCount> foot_fz_n{};
  double sum_abs_torque_nm = 0.0;  ///< Σ over the 18 joints of |τ|
  double sum_abs_power_w = 0.0;    ///< Σ over the 18 joints of |τ·ω|
  bool body_ground_contact = false;
};

struct MetricsOptions {
  /// Touchdown = contact rising edge after the foot was off the ground at least this long
  /// (filters contact chatter).
  double min_air_s = 0.05;
  /// Falls are only counted once the body has been clear of the ground this long (so a run that
  /// starts lying down is not a fall); 0 counts from the first step.
  double fall_arm_clear_s = 0.0;
  /// Steady part starts at time_to_stable_s; when no stable gait is found, at this fraction of
  /// the run.
  double fallback_steady_fraction = 0.25;
};

/// SPEC §9, over the steady part [steady_start_s, duration_s] unless said otherwise.
struct GaitMetrics {
  double duration_s = 0.0;  ///< whole run
  double steady_start_s = 0.0;
  double distance_m = 0.0;             ///< +Y displacement of the body, whole run
  double steady_distance_m = 0.0;      ///< +Y displacement over the steady part
  double speed_m_per_min = 0.0;        ///< steady_distance_m per minute of steady part
  double lateral_drift_m_per_m = 0.0;  ///< |ΔX| / |ΔY| over the steady part
  double heading_change_deg = 0.0;     ///< yaw change over the whole run (signed, left > 0)
  double cycle_period_s = 0.0;         ///< mean step-cycle period (per-leg touchdown to touchdown)
  double cycle_period_cv = 0.0;        ///< std / mean of those periods
  int cycles = 0;                      ///< periods counted in the steady part
  double touchdown_spread_s = 0.0;     ///< mean spread of touchdown times within a tripod group
  std::optional<double> time_to_stable_s;  ///< first time after which periods stay within ±10 %
  double min_body_height_m = 0.0;
  double mean_body_height_m = 0.0;
  double body_height_std_m = 0.0;
  double max_roll_deg = 0.0;
  double max_pitch_deg = 0.0;
  double max_tilt_deg = 0.0;
  bool fell = false;                      ///< any body–ground contact once armed (whole run)
  std::optional<double> fall_time_s;      ///< first such contact
  std::optional<double> fall_distance_m;  ///< body displacement along +Y at that contact
  double mean_abs_torque_nm = 0.0;        ///< per joint and step
  double energy_j = 0.0;                  ///< Σ|τ·ω|Δt over the steady part
  double energy_j_per_m = 0.0;            ///< energy_j / |steady_distance_m| (0 when not moving)
  std::array<double, kLegCount> stance_load_n{};  ///< mean Fz per leg while in contact
};

/// Indices i at which a foot touches down in a contact sequence sampled at times t_s[i]: a rising
/// edge after the foot was off the ground at least `min_air_s`, counted from its first sample
/// off (so chatter is no step). A foot that starts on the ground touches down only after it has
/// lifted. The metrics' rule, for anyone who needs the same steps.
std::vector<std::size_t> TouchdownIndices(const std::vector<bool>& contact,
                                          const std::vector<double>& t_s, double min_air_s);

/// Collects samples step by step (cheap: one small struct per step) and computes the metrics.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(MetricsOptions options = {});
  void Reserve(std::size_t steps) { samples_.reserve(steps); }
  void Add(const MetricsSample& sample);
  /// Metrics of everything added so far; cheap enough to call every few seconds for live views.
  GaitMetrics Compute() const;
  std::size_t size() const { return samples_.size(); }
  const std::vector<MetricsSample>& samples() const { return samples_; }

 private:
  MetricsOptions options_;
  std::vector<MetricsSample> samples_;
};

}  // namespace hexapod
