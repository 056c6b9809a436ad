// Tests for SPEC §7.2's fitness functions (sim/evolve/fitness.hpp).

#include "sim/evolve/fitness.hpp"

#include <gtest/gtest.h>

namespace hexapod {
namespace {

TEST(Fitness, StandingPerJoint) {
  EXPECT_DOUBLE_EQ(StandingJointFitness(0.0), 1.0);
  EXPECT_DOUBLE_EQ(StandingJointFitness(1.0), 0.5);
  EXPECT_DOUBLE_EQ(StandingJointFitness(-1.0), 0.5);
  EXPECT_DOUBLE_EQ(StandingJointFitness(9.0), 0.1);
  // The standing target 0.9 means within 1/9 rad (6.4°).
  EXPECT_GE(StandingJointFitness(1.0 / 9.0 - 1e-9), 0.9);
  EXPECT_LT(StandingJointFitness(DegToRad(6.5)), 0.9);
}

TEST(Fitness, TargetForms) {
  EXPECT_DOUBLE_EQ(TargetFitness(3.0, 3.0), 1.0);
  EXPECT_DOUBLE_EQ(TargetFitness(2.0, 3.0), 0.5);
  EXPECT_DOUBLE_EQ(TargetFitness(4.0, 3.0), 0.5);
  EXPECT_DOUBLE_EQ(RelativeTargetFitness(40.0, 40.0), 1.0);
  EXPECT_DOUBLE_EQ(RelativeTargetFitness(0.0, 40.0), 0.5);  // not moving at all
  EXPECT_DOUBLE_EQ(RelativeTargetFitness(-40.0, 40.0), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(RelativeTargetFitness(0.2, -0.4), 1.0 / 2.5);
  EXPECT_DOUBLE_EQ(RelativeTargetFitness(1.0, 0.0), 0.5);  // zero target: the absolute form
  EXPECT_DOUBLE_EQ(WalkDistanceFitness(-0.3), -0.3);
}

TEST(Fitness, FallHalvesPositiveFitnessOnly) {
  EXPECT_DOUBLE_EQ(FallPenalised(0.96, false), 0.96);
  EXPECT_DOUBLE_EQ(FallPenalised(0.96, true), 0.48);
  EXPECT_DOUBLE_EQ(FallPenalised(-2.0, true), -2.0);
  EXPECT_LT(FallPenalised(1.0, true), 0.9);  // a fallen robot never reaches the stand target
}

TEST(Fitness, WalkSubFitnessEarnsStrokesAndFootMotion) {
  WalkSubFitness sub;
  WalkStepSample s;
  const int hip1 = JointIndex(2, JointKind::kHip1);
  const int hip2 = JointIndex(2, JointKind::kHip2);
  const int knee = JointIndex(2, JointKind::kKnee);
  // Leg 2 swings from −20° to +20° with its foot unloaded moving 0.1 m forward ...
  s.swing[2] = true;
  s.loaded[2] = false;
  for (int i = 0; i <= 10; ++i) {
    s.angle_deg[hip1] = -20.0 + 4.0 * i;
    s.foot_forward_m[2] = 0.01 * i;
    sub.Add(s);
  }
  EXPECT_NEAR(sub.Values()[hip1], 40.0, 1e-12);
  EXPECT_NEAR(sub.Values()[hip2], 0.1, 1e-12);
  // ... then strokes back in stance, loaded, the foot moving 0.1 m backwards: another 40 and 0.1.
  s.swing[2] = false;
  s.loaded[2] = true;
  for (int i = 1; i <= 10; ++i) {
    s.angle_deg[hip1] = 20.0 - 4.0 * i;
    s.foot_forward_m[2] = 0.1 - 0.01 * i;
    sub.Add(s);
  }
  EXPECT_NEAR(sub.Values()[hip1], 80.0, 1e-12);
  EXPECT_NEAR(sub.Values()[hip2], 0.2, 1e-12);
  EXPECT_EQ(sub.Values()[hip2], sub.Values()[knee]);
  // A leg that strokes the wrong way earns negative values; idle legs earn nothing.
  s.loaded[2] = false;
  s.foot_forward_m[2] = -0.1;  // unloaded and moving backwards
  sub.Add(s);
  EXPECT_NEAR(sub.Values()[hip2], 0.1, 1e-12);
  EXPECT_EQ(sub.Values()[JointIndex(0, JointKind::kHip1)], 0.0);
}

}  // namespace
}  // namespace hexapod
