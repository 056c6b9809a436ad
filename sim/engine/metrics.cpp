#include "sim/engine/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hexapod {
namespace {

// Sample times are sums of dt: compare thresholds with a little slack.
constexpr double kTimeEps = 1e-9;
// SPEC §9: a period is stable when within ±10 % of the steady mean.
constexpr double kStableBand = 0.10;
// A stable stretch must hold at least two cycles of every leg: fewer cannot tell a stable gait
// from noise, and the steady part would be a sliver at the end of the run.
constexpr std::size_t kMinSteadyPeriods = 2 * kLegCount;
// Below this (1 cm) the robot has not walked: per-metre ratios would only show noise.
constexpr double kMinDistanceM = 0.01;

struct Period {
  double start_s = 0.0;  // touchdown that opens the cycle
  double end_s = 0.0;    // next touchdown of the same leg
  double Length() const { return end_s - start_s; }
};

using Touchdowns = std::array<std::vector<double>, kLegCount>;

// Touchdown times per leg (ascending), by TouchdownIndices' rule.
Touchdowns FindTouchdowns(const std::vector<MetricsSample>& samples, double min_air_s) {
  Touchdowns touchdowns;
  std::vector<double> t(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) t[i] = samples[i].t_s;
  std::vector<bool> contact(samples.size());
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (std::size_t i = 0; i < samples.size(); ++i) contact[i] = samples[i].contact[leg];
    for (std::size_t i : TouchdownIndices(contact, t, min_air_s)) touchdowns[leg].push_back(t[i]);
  }
  return touchdowns;
}

// Periods of all legs pooled and ordered by end time (ties by start), so that "later periods"
// means "cycles completed later", whatever the leg.
std::vector<Period> PooledPeriods(const Touchdowns& touchdowns) {
  std::vector<Period> periods;
  for (const std::vector<double>& times : touchdowns) {
    for (std::size_t i = 1; i < times.size(); ++i) periods.push_back({times[i - 1], times[i]});
  }
  std::sort(periods.begin(), periods.end(), [](const Period& a, const Period& b) {
    return a.end_s != b.end_s ? a.end_s < b.end_s : a.start_s < b.start_s;
  });
  return periods;
}

double Median(std::vector<double> values) {
  const std::size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(values.begin(), values.begin() + mid));
}

// On the pooled periods ordered by end time: the steady mean is the median of the later half
// (robust to a few outliers); the gait is stable from the end of the last out-of-band period, or
// from the first touchdown that opens a period when none is out of band. Pooling the six legs
// gives several times more periods than one leg, and a leg that stumbles late still counts.
std::optional<double> TimeToStable(const std::vector<Period>& periods) {
  if (periods.size() < kMinSteadyPeriods) return std::nullopt;
  std::vector<double> later_half;
  for (std::size_t i = periods.size() / 2; i < periods.size(); ++i) {
    later_half.push_back(periods[i].Length());
  }
  const double steady = Median(std::move(later_half));
  if (!(steady > 0.0)) return std::nullopt;
  const auto in_band = [&](const Period& p) {
    return std::abs(p.Length() - steady) <= kStableBand * steady + kTimeEps;
  };
  for (std::size_t i = periods.size(); i-- > 0;) {
    if (in_band(periods[i])) continue;
    if (periods.size() - (i + 1) < kMinSteadyPeriods) return std::nullopt;  // unsettled at the end
    return periods[i].end_s;
  }
  return std::min_element(periods.begin(), periods.end(),
                          [](const Period& a, const Period& b) { return a.start_s < b.start_s; })
      ->start_s;
}

// Touchdown of `times` (ascending) nearest to t, if within max_gap_s.
std::optional<double> Nearest(const std::vector<double>& times, double t, double max_gap_s) {
  const auto it = std::lower_bound(times.begin(), times.end(), t);
  std::optional<double> best;
  if (it != times.end()) best = *it;
  if (it != times.begin() && (!best || t - *(it - 1) < *best - t)) best = *(it - 1);
  if (best && std::abs(*best - t) <= max_gap_s) return best;
  return std::nullopt;
}

// Mean max−min of the touchdown times of a tripod group, one event per touchdown of the group's
// first leg from steady_start_s on, when both other legs touch down within max_gap_s of it.
double TouchdownSpread(const Touchdowns& touchdowns, double steady_start_s, double max_gap_s) {
  double sum = 0.0;
  int events = 0;
  for (const std::array<int, 3>& group : kGroupLegs) {
    for (const double t0 : touchdowns[group[0]]) {
      if (t0 < steady_start_s - kTimeEps) continue;
      double lo = t0, hi = t0;
      bool complete = true;
      for (int k = 1; k < 3 && complete; ++k) {
        const std::optional<double> t = Nearest(touchdowns[group[k]], t0, max_gap_s);
        complete = t.has_value();
        if (complete) lo = std::min(lo, *t), hi = std::max(hi, *t);
      }
      if (complete) sum += hi - lo, ++events;
    }
  }
  return events > 0 ? sum / events : 0.0;
}

// Yaw change with each step's difference wrapped into [−π, π], so crossing ±π is no jump.
double UnwrappedYawChange(const std::vector<MetricsSample>& samples) {
  double change = 0.0;
  for (std::size_t i = 1; i < samples.size(); ++i) {
    change += std::remainder(samples[i].yaw_rad - samples[i - 1].yaw_rad, 2.0 * std::numbers::pi);
  }
  return change;
}

// First body–ground contact once armed; contact before arming restarts the clear-time count.
void DetectFall(const std::vector<MetricsSample>& samples, double arm_clear_s, GaitMetrics& m) {
  bool armed = arm_clear_s <= 0.0;
  bool clear = false;
  double clear_since_s = 0.0;
  for (const MetricsSample& s : samples) {
    if (s.body_ground_contact) {
      if (armed) {
        m.fell = true;
        m.fall_time_s = s.t_s;
        m.fall_distance_m = s.body_y_m - samples.front().body_y_m;
        return;
      }
      clear = false;
    } else {
      if (!clear) clear = true, clear_since_s = s.t_s;
      armed = armed || s.t_s - clear_since_s >= arm_clear_s - kTimeEps;
    }
  }
}

}  // namespace

std::vector<std::size_t> TouchdownIndices(const std::vector<bool>& contact,
                                          const std::vector<double>& t_s, double min_air_s) {
  std::vector<std::size_t> touchdowns;
  std::optional<double> off_since;
  for (std::size_t i = 0; i < contact.size() && i < t_s.size(); ++i) {
    if (!contact[i]) {
      if (!off_since) off_since = t_s[i];
    } else if (off_since) {
      if (t_s[i] - *off_since >= min_air_s - kTimeEps) touchdowns.push_back(i);
      off_since.reset();
    }
  }
  return touchdowns;
}

MetricsAccumulator::MetricsAccumulator(MetricsOptions options) : options_(options) {}

void MetricsAccumulator::Add(const MetricsSample& sample) { samples_.push_back(sample); }

GaitMetrics MetricsAccumulator::Compute() const {
  GaitMetrics m;
  if (samples_.size() < 2) return m;  // no interval: nothing to measure
  const std::vector<MetricsSample>& samples = samples_;
  const MetricsSample& first = samples.front();
  const MetricsSample& last = samples.back();

  // Whole run.
  m.duration_s = std::max(0.0, last.t_s - first.t_s);
  m.distance_m = last.body_y_m - first.body_y_m;
  m.heading_change_deg = RadToDeg(UnwrappedYawChange(samples));
  DetectFall(samples, options_.fall_arm_clear_s, m);

  const Touchdowns touchdowns = FindTouchdowns(samples, options_.min_air_s);
  const std::vector<Period> periods = PooledPeriods(touchdowns);
  m.time_to_stable_s = TimeToStable(periods);
  const double fraction = std::clamp(options_.fallback_steady_fraction, 0.0, 1.0);
  m.steady_start_s = m.time_to_stable_s.value_or(first.t_s + fraction * m.duration_s);

  // Steady part: samples [i0, end). steady_start_s never exceeds the last sample time.
  std::size_t i0 = 0;
  while (i0 + 1 < samples.size() && samples[i0].t_s < m.steady_start_s - kTimeEps) ++i0;
  const MetricsSample& s0 = samples[i0];
  const double steady_s = last.t_s - s0.t_s;
  m.steady_distance_m = last.body_y_m - s0.body_y_m;
  const double abs_distance = std::abs(m.steady_distance_m);
  if (steady_s > 0.0) m.speed_m_per_min = m.steady_distance_m / steady_s * 60.0;
  if (abs_distance >= kMinDistanceM) {
    m.lateral_drift_m_per_m = std::abs(last.body_x_m - s0.body_x_m) / abs_distance;
  }

  // Periods completed inside the steady part. Strictly after its start: when it starts at the
  // end of the last out-of-band period, that period is excluded.
  std::vector<double> steady_periods;
  for (const Period& p : periods) {
    if (p.end_s > m.steady_start_s) steady_periods.push_back(p.Length());
  }
  m.cycles = static_cast<int>(steady_periods.size());
  if (!steady_periods.empty()) {
    double sum = 0.0, sq = 0.0;
    for (const double p : steady_periods) sum += p;
    m.cycle_period_s = sum / m.cycles;
    for (const double p : steady_periods) sq += (p - m.cycle_period_s) * (p - m.cycle_period_s);
    if (m.cycle_period_s > 0.0) m.cycle_period_cv = std::sqrt(sq / m.cycles) / m.cycle_period_s;
    m.touchdown_spread_s = TouchdownSpread(touchdowns, m.steady_start_s, 0.5 * m.cycle_period_s);
  }

  // Per-step statistics over the steady samples. Energy: each step's power times the interval
  // ending at that step, so the first steady sample contributes no interval.
  const double count = static_cast<double>(samples.size() - i0);
  double z_sum = 0.0, torque_sum = 0.0;
  m.min_body_height_m = s0.body_z_m;
  std::array<double, kLegCount> load_sum{};
  std::array<int, kLegCount> load_count{};
  for (std::size_t i = i0; i < samples.size(); ++i) {
    const MetricsSample& s = samples[i];
    m.min_body_height_m = std::min(m.min_body_height_m, s.body_z_m);
    z_sum += s.body_z_m;
    m.max_roll_deg = std::max(m.max_roll_deg, RadToDeg(std::abs(s.roll_rad)));
    m.max_pitch_deg = std::max(m.max_pitch_deg, RadToDeg(std::abs(s.pitch_rad)));
    m.max_tilt_deg = std::max(m.max_tilt_deg, RadToDeg(std::abs(s.tilt_rad)));
    torque_sum += s.sum_abs_torque_nm / kJointCount;
    if (i > i0) m.energy_j += s.sum_abs_power_w * (s.t_s - samples[i - 1].t_s);
    for (int leg = 0; leg < kLegCount; ++leg) {
      if (s.contact[leg]) load_sum[leg] += s.foot_fz_n[leg], ++load_count[leg];
    }
  }
  m.mean_body_height_m = z_sum / count;
  double z_sq = 0.0;
  for (std::size_t i = i0; i < samples.size(); ++i) {
    const double dz = samples[i].body_z_m - m.mean_body_height_m;
    z_sq += dz * dz;
  }
  m.body_height_std_m = std::sqrt(z_sq / count);
  m.mean_abs_torque_nm = torque_sum / count;
  if (abs_distance >= kMinDistanceM) m.energy_j_per_m = m.energy_j / abs_distance;
  for (int leg = 0; leg < kLegCount; ++leg) {
    if (load_count[leg] > 0) m.stance_load_n[leg] = load_sum[leg] / load_count[leg];
  }
  return m;
}

}  // namespace hexapod
