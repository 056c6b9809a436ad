#include "sim/experiments/walk_comparison.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hexapod {
namespace {

TEST(CompareSeries, FindsTheLagOfAShiftedSine) {
  const double dt = 0.005;
  std::vector<double> a, b;
  for (int i = 0; i < 2000; ++i) {
    const double t = i * dt;
    a.push_back(std::sin(2 * std::numbers::pi * t / 0.7));
    b.push_back(std::sin(2 * std::numbers::pi * (t - 0.05) / 0.7));  // b lags a by 50 ms
  }
  const SeriesComparison c = CompareSeries(a, b, dt);
  EXPECT_NEAR(c.phase_lag_s, 0.05, dt);
  EXPECT_LT(c.correlation, 0.95);  // unshifted they differ
  EXPECT_GT(c.correlation, 0.8);
  const SeriesComparison same = CompareSeries(a, a, dt);
  EXPECT_DOUBLE_EQ(same.correlation, 1.0);
  EXPECT_EQ(same.rms_difference, 0.0);
  EXPECT_EQ(same.phase_lag_s, 0.0);
}

TEST(CompareWalks, SwappingAJointForAnIdenticalPidChangesNothing) {
  Scenario s;
  const PidController same(PresetGains("default")[JointIndex(1, JointKind::kHip1)]);
  const WalkComparison r = CompareWalks(s, 3.0, {{JointIndex(1, JointKind::kHip1), &same}});
  ASSERT_EQ(r.joints.size(), 1u);
  const JointComparison& c = r.joints.begin()->second;
  EXPECT_DOUBLE_EQ(c.angle.correlation, 1.0);
  EXPECT_EQ(c.torque.rms_difference, 0.0);
  EXPECT_EQ(r.swapped.distance_m, r.baseline.distance_m);
  EXPECT_EQ(c.baseline_angle_deg.size(), 600u);
}

TEST(CompareWalks, AWeakJointShowsUp) {
  Scenario s;
  const PidController weak(PidGains{1.0, 0.0, 0.0, {}, {}});
  const int joint = JointIndex(1, JointKind::kHip1);
  const WalkComparison r = CompareWalks(s, 5.0, {{joint, &weak}});
  EXPECT_GT(r.joints.at(joint).angle.rms_difference, 1.0);  // degrees
  EXPECT_LT(r.joints.at(joint).torque.correlation, 0.9);
}

}  // namespace
}  // namespace hexapod
