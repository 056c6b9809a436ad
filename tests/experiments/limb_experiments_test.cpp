#include "sim/experiments/limb_experiments.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexapod {
namespace {

// Without gravity, a pure P controller makes an undamped oscillator around the target:
// θ(t) = θ*(1 − cos ωt), ω = √(Kp / I).
TEST(StepResponse, PureProportionalWithoutGravityIsTheAnalyticOscillation) {
  LimbRunSpec spec;
  spec.rig.gravity_z = 0.0;
  spec.gains = {1.0, 0.0, 0.0, {}, {}};
  spec.seconds = 3.0;
  const StepResponse r = RunStepResponse(spec);
  ASSERT_EQ(r.samples.size(), 601u);
  const double omega = std::sqrt(spec.gains.kp / spec.rig.InertiaAboutHinge());
  for (const LimbSample& s : r.samples) {
    const double expected = 45.0 * (1.0 - std::cos(omega * s.t_s));
    ASSERT_NEAR(s.angle_deg, expected, 0.6) << "t = " << s.t_s;
    EXPECT_NEAR(s.p_nm, DegToRad(45.0 - s.angle_deg), 1e-12);
    EXPECT_EQ(s.i_nm, 0.0);
    EXPECT_EQ(s.d_nm, 0.0);
  }
  EXPECT_NEAR(r.summary.overshoot_deg, 45.0, 0.5);  // peaks at twice the target
  EXPECT_GE(r.summary.overshoot_count, 2);
  EXPECT_FALSE(r.summary.settling_time_s.has_value());
}

TEST(StepResponse, SummaryOfTheStudyGains) {
  LimbRunSpec spec;  // Kp 6, Ki 9, Kd 0.1, 45°, with gravity
  const StepResponse r = RunStepResponse(spec);
  const StepResponseSummary& s = r.summary;
  ASSERT_TRUE(s.time_to_target_s && s.settling_time_s);
  EXPECT_LT(*s.time_to_target_s, *s.settling_time_s);
  EXPECT_GT(s.overshoot_deg, 10.0);  // lightly damped
  EXPECT_GE(s.overshoot_count, 3);
  EXPECT_NEAR(s.final_angle_deg, 45.0, 2.0);
  // Σ e² over the steps, from the samples themselves.
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < r.samples.size(); ++k) {
    sum += std::pow(DegToRad(45.0 - r.samples[k].angle_deg), 2);
  }
  EXPECT_NEAR(s.sum_sq_error, sum, 1e-9 * sum);
  EXPECT_EQ(RunStepResponse(spec, false).summary.sum_sq_error, s.sum_sq_error);
}

TEST(StepResponse, MoreDampingMeansLessOvershoot) {
  LimbRunSpec light, heavy;
  heavy.gains.kd = 0.4;
  EXPECT_LT(RunStepResponse(heavy).summary.overshoot_deg,
            RunStepResponse(light).summary.overshoot_deg);
}

TEST(GridAxis, ValuesAreInclusiveAndClean) {
  const auto v = GridAxis{0.1, 10.2, 0.1}.Values();
  ASSERT_EQ(v.size(), 102u);
  EXPECT_EQ(v[2], 0.3);
  EXPECT_EQ(v.back(), 10.2);
  EXPECT_EQ(GridAxis({6, 6, 1}).Values(), std::vector<double>{6});
  EXPECT_THROW(GridAxis({2, 1, 0.1}).Values(), std::invalid_argument);
  EXPECT_THROW(GridAxis({0, 1, 0}).Values(), std::invalid_argument);
  EXPECT_THROW(GridAxis({0, 1, -0.1}).Values(), std::invalid_argument);
}

GainSweepSpec SmallSweep() {
  GainSweepSpec spec;
  spec.kp = {0.5, 2.5, 1.0};  // 3 values
  spec.ki = {0.1, 0.4, 0.1};  // 4 values
  spec.run.seconds = 1.0;
  return spec;
}

TEST(GainSweep, RowsComeInGridOrderAndMatchSingleRuns) {
  const GainSweepSpec spec = SmallSweep();
  const auto rows = RunGainSweep(spec, 2);
  ASSERT_EQ(rows.size(), 12u);
  const auto kps = spec.kp.Values(), kis = spec.ki.Values();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].kp, kps[i / kis.size()]);
    EXPECT_EQ(rows[i].ki, kis[i % kis.size()]);
    EXPECT_EQ(rows[i].kd, 0.1);
    LimbRunSpec single = spec.run;
    single.gains.kp = rows[i].kp;
    single.gains.ki = rows[i].ki;
    const auto s = RunStepResponse(single, false).summary;
    EXPECT_EQ(rows[i].sum_sq_error, s.sum_sq_error) << i;
    EXPECT_EQ(rows[i].time_to_target_s, s.time_to_target_s) << i;
  }
}

TEST(GainSweep, IdenticalForAnyWorkerCount) {
  const GainSweepSpec spec = SmallSweep();
  const auto one = RunGainSweep(spec, 1);
  for (int workers : {2, 3, 8}) {
    const auto many = RunGainSweep(spec, workers);
    ASSERT_EQ(many.size(), one.size());
    for (std::size_t i = 0; i < one.size(); ++i) {
      EXPECT_EQ(many[i].sum_sq_error, one[i].sum_sq_error) << workers << " workers, row " << i;
    }
  }
}

TEST(GainSweep, ReportsProgressAndStopsWhenCancelled) {
  const GainSweepSpec spec = SmallSweep();
  std::size_t last = 0;
  RunGainSweep(spec, 2, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 12u);
    EXPECT_GE(done, last);
    last = done;
  });
  EXPECT_EQ(last, 12u);
  CancelToken cancel{true};
  EXPECT_TRUE(RunGainSweep(spec, 2, {}, &cancel).empty());
}

TEST(GainSweep, RejectsNegativeGains) {
  GainSweepSpec spec = SmallSweep();
  spec.kp = {-1.0, 1.0, 1.0};
  EXPECT_THROW(RunGainSweep(spec, 1), std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
