// Gait metrics (SPEC §9) on synthetic trajectories with known answers.

#include "sim/engine/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace hexapod {
namespace {

constexpr double kDt = 0.005;
constexpr double kTol = 1e-9;

// n samples at t = i·dt, everything else zero.
std::vector<MetricsSample> MakeSamples(int n) {
  std::vector<MetricsSample> samples(n);
  for (int i = 0; i < n; ++i) samples[i].t_s = i * kDt;
  return samples;
}

// Square-wave contact: touchdown at samples offset + k·period, stance for `stance` samples.
void SquareWave(std::vector<MetricsSample>& samples, int leg, int period, int offset, int stance) {
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    const int phase = ((i - offset) % period + period) % period;
    samples[i].contact[leg] = phase < stance;
  }
}

// Contact only during [td, td + stance) for each touchdown sample td; the foot starts in the air.
void Steps(std::vector<MetricsSample>& samples, int leg, const std::vector<int>& touchdowns,
           int stance) {
  for (MetricsSample& s : samples) s.contact[leg] = false;
  for (const int td : touchdowns) {
    for (int i = td; i < td + stance && i < static_cast<int>(samples.size()); ++i) {
      samples[i].contact[leg] = true;
    }
  }
}

// Tripod gait, 1 s period (200 samples), duty 0.6, group B half a cycle after group A; `delay`
// adds per-leg touchdown delays in samples.
void Tripod(std::vector<MetricsSample>& samples, const std::array<int, kLegCount>& delay = {}) {
  for (int leg = 0; leg < kLegCount; ++leg) {
    SquareWave(samples, leg, 200, (leg % 2) * 100 + delay[leg], 120);
  }
}

GaitMetrics Measure(const std::vector<MetricsSample>& samples, MetricsOptions options = {}) {
  MetricsAccumulator acc(options);
  acc.Reserve(samples.size());
  for (const MetricsSample& s : samples) acc.Add(s);
  EXPECT_EQ(acc.size(), samples.size());
  return acc.Compute();
}

void ExpectFinite(const GaitMetrics& m) {
  for (const double v : {m.duration_s,
                         m.steady_start_s,
                         m.distance_m,
                         m.steady_distance_m,
                         m.speed_m_per_min,
                         m.lateral_drift_m_per_m,
                         m.heading_change_deg,
                         m.cycle_period_s,
                         m.cycle_period_cv,
                         m.touchdown_spread_s,
                         m.min_body_height_m,
                         m.mean_body_height_m,
                         m.body_height_std_m,
                         m.max_roll_deg,
                         m.max_pitch_deg,
                         m.max_tilt_deg,
                         m.mean_abs_torque_nm,
                         m.energy_j,
                         m.energy_j_per_m,
                         m.time_to_stable_s.value_or(0.0),
                         m.fall_time_s.value_or(0.0)}) {
    EXPECT_TRUE(std::isfinite(v));
  }
  for (const double v : m.stance_load_n) EXPECT_TRUE(std::isfinite(v));
}

TEST(Metrics, EmptyAndSingleSampleGiveZeros) {
  for (const int n : {0, 1}) {
    std::vector<MetricsSample> samples = MakeSamples(n);
    for (MetricsSample& s : samples) s.body_ground_contact = true, s.body_y_m = 1.0;
    const GaitMetrics m = Measure(samples);
    ExpectFinite(m);
    EXPECT_EQ(m.duration_s, 0.0);
    EXPECT_EQ(m.speed_m_per_min, 0.0);
    EXPECT_EQ(m.cycles, 0);
    EXPECT_EQ(m.energy_j_per_m, 0.0);
    EXPECT_FALSE(m.fell);
    EXPECT_FALSE(m.time_to_stable_s.has_value());
  }
}

TEST(Metrics, StandingStillHasNoNaN) {
  // Two samples at the same time, no motion, no steps: every ratio must be guarded.
  std::vector<MetricsSample> samples(2);
  const GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  EXPECT_EQ(m.speed_m_per_min, 0.0);
  EXPECT_EQ(m.lateral_drift_m_per_m, 0.0);
  EXPECT_EQ(m.energy_j_per_m, 0.0);
  EXPECT_EQ(m.cycle_period_cv, 0.0);
}

TEST(Metrics, RegularWalkSpeedDriftHeadingAndPeriod) {
  std::vector<MetricsSample> samples = MakeSamples(4001);  // 20 s
  for (MetricsSample& s : samples) {
    s.body_y_m = 0.1 * s.t_s;        // 6 m/min
    s.body_x_m = 0.02 * s.body_y_m;  // 2 cm drift per metre
    s.yaw_rad = 0.3 * s.t_s / 20.0;  // 0.3 rad left turn over the run
  }
  Tripod(samples);
  const GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  EXPECT_NEAR(m.duration_s, 20.0, kTol);
  EXPECT_NEAR(m.distance_m, 2.0, kTol);
  // Every period is 1 s, so the gait is stable from the first touchdown that opens a period:
  // group B's at 0.5 s (group A starts on the ground, first touchdown at 1 s).
  ASSERT_TRUE(m.time_to_stable_s.has_value());
  EXPECT_NEAR(*m.time_to_stable_s, 0.5, kTol);
  EXPECT_NEAR(m.steady_start_s, 0.5, kTol);
  EXPECT_NEAR(m.steady_distance_m, 1.95, kTol);
  EXPECT_NEAR(m.speed_m_per_min, 6.0, kTol);
  EXPECT_NEAR(m.lateral_drift_m_per_m, 0.02, kTol);
  EXPECT_NEAR(m.heading_change_deg, RadToDeg(0.3), kTol);
  EXPECT_NEAR(m.cycle_period_s, 1.0, kTol);
  EXPECT_NEAR(m.cycle_period_cv, 0.0, kTol);
  EXPECT_EQ(m.cycles, 6 * 19);  // 20 touchdowns per leg
  EXPECT_NEAR(m.touchdown_spread_s, 0.0, kTol);
  EXPECT_FALSE(m.fell);
}

TEST(Metrics, HeadingUnwrapsAcrossPi) {
  std::vector<MetricsSample> samples = MakeSamples(401);
  for (MetricsSample& s : samples) {
    // A left turn of 2π − 6 rad from 3 rad through π: the stored yaw jumps to −π and ends at −3.
    s.yaw_rad =
        std::remainder(3.0 + (2.0 * std::numbers::pi - 6.0) * s.t_s / 2.0, 2.0 * std::numbers::pi);
  }
  EXPECT_NEAR(samples.back().yaw_rad, -3.0, 1e-9);
  const GaitMetrics m = Measure(samples);
  EXPECT_NEAR(m.heading_change_deg, RadToDeg(2.0 * std::numbers::pi - 6.0), 1e-9);
}

TEST(Metrics, TouchdownSpreadWithinTripods) {
  std::vector<MetricsSample> samples = MakeSamples(4001);
  // Legs 4 and 5 touch down 4 samples (0.02 s) after the rest of their group.
  Tripod(samples, {0, 0, 0, 0, 4, 4});
  const GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  // Leg 4 starts in the air only 0.02 s before its "touchdown" at 0.02 s: too short to count.
  // Leg 0's last touchdown (20 s) has no leg-4 partner within half a period (leg 4's would be
  // at 20.02 s, past the end; 19.02 s is 0.98 s away), so it is no event. All other events have
  // a spread of exactly 0.02 s.
  EXPECT_NEAR(m.touchdown_spread_s, 0.02, kTol);
  EXPECT_NEAR(m.cycle_period_s, 1.0, kTol);
  EXPECT_NEAR(m.cycle_period_cv, 0.0, kTol);
}

TEST(Metrics, TimeToStableAfterIrregularStart) {
  std::vector<MetricsSample> samples = MakeSamples(4001);
  // Group A: periods 0.6, 1.4, 0.7, 1.3 s, then 1 s from 5 s on; group B the same 0.5 s later.
  std::vector<int> a = {200, 320, 600, 740};
  for (int td = 1000; td <= 3800; td += 200) a.push_back(td);
  std::vector<int> b;
  for (const int td : a) b.push_back(td + 100);
  for (int leg = 0; leg < kLegCount; ++leg) Steps(samples, leg, leg % 2 == 0 ? a : b, 60);
  // Slow at first: the speed must come from the steady part only.
  for (MetricsSample& s : samples)
    s.body_y_m = s.t_s < 5.5 ? 0.05 * s.t_s : 0.275 + 0.1 * (s.t_s - 5.5);
  const GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  // The last out-of-band period is group B's 4.2 → 5.5 s.
  ASSERT_TRUE(m.time_to_stable_s.has_value());
  EXPECT_NEAR(*m.time_to_stable_s, 5.5, kTol);
  EXPECT_NEAR(m.steady_start_s, 5.5, kTol);
  EXPECT_NEAR(m.cycle_period_s, 1.0, kTol);
  EXPECT_NEAR(m.cycle_period_cv, 0.0, kTol);
  EXPECT_EQ(m.cycles, 6 * 14);  // periods ending at 6..19 s (A) and 6.5..19.5 s (B)
  EXPECT_NEAR(m.speed_m_per_min, 6.0, kTol);
  EXPECT_NEAR(m.touchdown_spread_s, 0.0, kTol);
}

TEST(Metrics, NoStableGaitFallsBackToFraction) {
  // Feet never lift: no touchdowns, so the steady part is the last 75 % of the run.
  std::vector<MetricsSample> samples = MakeSamples(4001);
  for (MetricsSample& s : samples) {
    s.contact.fill(true);
    s.body_y_m = s.t_s < 5.0 ? 0.0 : 0.2 * (s.t_s - 5.0);
  }
  GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  EXPECT_FALSE(m.time_to_stable_s.has_value());
  EXPECT_NEAR(m.steady_start_s, 5.0, kTol);
  EXPECT_NEAR(m.speed_m_per_min, 12.0, kTol);
  EXPECT_EQ(m.cycles, 0);
  EXPECT_EQ(m.cycle_period_s, 0.0);
  EXPECT_EQ(m.touchdown_spread_s, 0.0);

  MetricsOptions options;
  options.fallback_steady_fraction = 0.5;
  m = Measure(samples, options);
  EXPECT_NEAR(m.steady_start_s, 10.0, kTol);
}

TEST(Metrics, LastPeriodOutOfBandIsNotStable) {
  std::vector<MetricsSample> samples = MakeSamples(3991);  // 19.95 s
  Tripod(samples);
  // Leg 5 stumbles at the end: touchdowns ..., 18.5 s, then 19.9 s, a 1.4 s period that is the
  // last one completed (group A's last touchdown is at 19 s, legs 1 and 3's at 19.5 s).
  std::vector<int> leg5;
  for (int td = 100; td <= 3700; td += 200) leg5.push_back(td);
  leg5.push_back(3980);
  Steps(samples, 5, leg5, 60);
  const GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  EXPECT_FALSE(m.time_to_stable_s.has_value());
  EXPECT_NEAR(m.steady_start_s, 0.25 * 19.95, kTol);
  // Periods ending after 4.9875 s: 15 per leg for A (5..19 s), 15 for legs 1 and 3 (5.5..19.5 s),
  // and for leg 5 the 14 regular ones (5.5..18.5 s) plus the stumble.
  EXPECT_EQ(m.cycles, 6 * 15);
  EXPECT_GT(m.cycle_period_cv, 0.0);
}

TEST(Metrics, ContactChatterIsNotATouchdown) {
  std::vector<MetricsSample> clean = MakeSamples(4001);
  Tripod(clean);
  std::vector<MetricsSample> noisy = clean;
  for (int i = 0; i < static_cast<int>(noisy.size()); ++i) {
    const int phase_a = i % 200;
    for (int leg = 0; leg < kLegCount; ++leg) {
      const int phase = leg % 2 == 0 ? phase_a : (i + 100) % 200;
      // Mid-stance 2-sample dropout, and a 1-sample bounce right after touchdown.
      if (phase == 50 || phase == 51 || phase == 2) noisy[i].contact[leg] = false;
    }
  }
  const GaitMetrics c = Measure(clean);
  const GaitMetrics n = Measure(noisy);
  ExpectFinite(n);
  EXPECT_EQ(n.cycles, c.cycles);
  EXPECT_NEAR(n.cycle_period_s, 1.0, kTol);
  EXPECT_NEAR(n.cycle_period_cv, 0.0, kTol);
  ASSERT_TRUE(n.time_to_stable_s.has_value());
  EXPECT_NEAR(*n.time_to_stable_s, *c.time_to_stable_s, kTol);
  EXPECT_NEAR(n.touchdown_spread_s, 0.0, kTol);

  // With a debounce shorter than the dropouts, they do count: each cycle splits into three.
  MetricsOptions options;
  options.min_air_s = 0.005;
  const GaitMetrics raw = Measure(noisy, options);
  EXPECT_GT(raw.cycles, 2 * c.cycles);
  EXPECT_GT(raw.cycle_period_cv, 0.5);
}

TEST(Metrics, FallOnlyAfterArming) {
  std::vector<MetricsSample> samples = MakeSamples(4001);
  for (MetricsSample& s : samples) {
    // Lying until 1 s, clear for 0.2 s, down again until 1.3 s, a bump at 1.6 s (0.6 s after
    // the first clearance began, but only 0.3 s after the last), then clear until a fall at 10 s.
    const auto during = [&](double from, double to) {
      return s.t_s > from - 1e-9 && s.t_s < to - 1e-9;
    };
    s.body_ground_contact =
        s.t_s < 1.0 - 1e-9 || during(1.2, 1.3) || during(1.6, 1.65) || s.t_s > 10.0 - 1e-9;
    s.body_y_m = 0.1 * s.t_s;
  }
  MetricsOptions options;
  options.fall_arm_clear_s = 0.5;
  GaitMetrics m = Measure(samples, options);
  ExpectFinite(m);
  EXPECT_TRUE(m.fell);
  ASSERT_TRUE(m.fall_time_s.has_value());
  EXPECT_NEAR(*m.fall_time_s, 10.0, kTol);
  EXPECT_NEAR(m.fall_distance_m.value_or(-1.0), 1.0, kTol);  // 0.1 m/s for 10 s

  options.fall_arm_clear_s = 0.0;  // armed from the first sample
  m = Measure(samples, options);
  EXPECT_TRUE(m.fell);
  EXPECT_NEAR(m.fall_time_s.value_or(-1.0), 0.0, kTol);

  options.fall_arm_clear_s = 0.1;  // armed during the short 0.2 s clearance
  m = Measure(samples, options);
  EXPECT_NEAR(m.fall_time_s.value_or(-1.0), 1.2, kTol);

  options.fall_arm_clear_s = 9.0;  // never clear that long before 10 s
  m = Measure(samples, options);
  EXPECT_FALSE(m.fell);
  EXPECT_FALSE(m.fall_time_s.has_value());
  EXPECT_FALSE(m.fall_distance_m.has_value());
}

TEST(Metrics, SteadyStatsLoadsTorqueAndEnergy) {
  std::vector<MetricsSample> samples = MakeSamples(4001);
  Tripod(samples);  // stable from 0.5 s: samples 100..4000 are steady
  const int steady_count = 3901;
  for (int i = 0; i < static_cast<int>(samples.size()); ++i) {
    MetricsSample& s = samples[i];
    const bool steady = i >= 100;
    s.body_y_m = 0.1 * s.t_s;
    // Before the steady part: lying low, tilted, straining. None of it may leak in.
    s.body_z_m = steady ? 0.2 : 0.05;
    s.roll_rad = steady ? 0.0 : 1.0;
    s.pitch_rad = steady ? 0.0 : 1.0;
    s.tilt_rad = steady ? 0.0 : 1.0;
    s.sum_abs_torque_nm = steady ? 18.0 * 2.5 : 1000.0;
    s.sum_abs_power_w = steady ? 36.0 : 1000.0;
    for (int leg = 0; leg < kLegCount; ++leg) {
      // A load only while in contact; a junk value in the air must be ignored.
      s.foot_fz_n[leg] = s.contact[leg] ? 10.0 * (leg + 1) : -50.0;
    }
  }
  samples[1000].body_z_m = 0.15;
  samples[2000].body_z_m = 0.25;
  samples[1500].roll_rad = -0.2;
  samples[1600].pitch_rad = 0.05;
  samples[1700].tilt_rad = -0.3;
  const GaitMetrics m = Measure(samples);
  ExpectFinite(m);
  ASSERT_NEAR(m.steady_start_s, 0.5, kTol);
  EXPECT_NEAR(m.min_body_height_m, 0.15, kTol);
  EXPECT_NEAR(m.mean_body_height_m, 0.2, kTol);
  EXPECT_NEAR(m.body_height_std_m, 0.05 * std::sqrt(2.0 / steady_count), kTol);
  EXPECT_NEAR(m.max_roll_deg, RadToDeg(0.2), kTol);
  EXPECT_NEAR(m.max_pitch_deg, RadToDeg(0.05), kTol);
  EXPECT_NEAR(m.max_tilt_deg, RadToDeg(0.3), kTol);
  EXPECT_NEAR(m.mean_abs_torque_nm, 2.5, kTol);
  EXPECT_NEAR(m.energy_j, 36.0 * 19.5, 1e-7);
  EXPECT_NEAR(m.energy_j_per_m, 36.0 * 19.5 / 1.95, 1e-6);
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_NEAR(m.stance_load_n[leg], 10.0 * (leg + 1), kTol) << "leg " << leg;
  }

  // A leg that never touches the ground has no load.
  for (MetricsSample& s : samples) s.contact[3] = false;
  EXPECT_EQ(Measure(samples).stance_load_n[3], 0.0);
}

}  // namespace
}  // namespace hexapod
