#include "sim/control/pid.hpp"

#include <gtest/gtest.h>

namespace hexapod {
namespace {

// Hand-computed: kp 2, ki 3, kd 0.5, dt 0.1, target 1, angles 0, 0.2, 0.5, 0.6.
TEST(Pid, MatchesHandComputedSequence) {
  Pid pid({2.0, 3.0, 0.5, {}, {}});
  // e = 1: P 2, I 3·0.1 = 0.3, D suppressed (run start).
  EXPECT_DOUBLE_EQ(pid.Update(1.0, 0.0, 0.1), 2.3);
  // e = 0.8: P 1.6, I 3·0.18 = 0.54, D still suppressed (second step).
  EXPECT_DOUBLE_EQ(pid.Update(1.0, 0.2, 0.1), 1.6 + 0.54);
  // e = 0.5: P 1.0, I 3·0.23 = 0.69, D 0.5·(0.5 − 0.8)/0.1 = −1.5.
  EXPECT_NEAR(pid.Update(1.0, 0.5, 0.1), 1.0 + 0.69 - 1.5, 1e-12);
  EXPECT_NEAR(pid.last_terms().d, -1.5, 1e-12);
  // e = 0.4: P 0.8, I 3·0.27 = 0.81, D 0.5·(−0.1)/0.1 = −0.5.
  EXPECT_NEAR(pid.Update(1.0, 0.6, 0.1), 0.8 + 0.81 - 0.5, 1e-12);
}

TEST(Pid, DerivativeQuietForThreeStepsAfterTargetChange) {
  Pid pid({1.0, 0.0, 1.0, {}, {}});
  for (int i = 0; i < 5; ++i) pid.Update(0.0, 0.1 * i, 0.01);
  EXPECT_NE(pid.last_terms().d, 0.0);
  pid.Update(1.0, 0.5, 0.01);  // target changes
  EXPECT_EQ(pid.last_terms().d, 0.0);
  pid.Update(1.0, 0.6, 0.01);
  EXPECT_EQ(pid.last_terms().d, 0.0);
  pid.Update(1.0, 0.7, 0.01);
  EXPECT_EQ(pid.last_terms().d, 0.0);
  pid.Update(1.0, 0.8, 0.01);  // fourth step after the change: derivative back
  EXPECT_NEAR(pid.last_terms().d, 1.0 * (0.2 - 0.3) / 0.01, 1e-9);
}

TEST(Pid, IntegralSurvivesTargetChangeAndResetClearsIt) {
  Pid pid({0.0, 1.0, 0.0, {}, {}});
  for (int i = 0; i < 10; ++i) pid.Update(1.0, 0.0, 0.1);
  EXPECT_NEAR(pid.integral(), 1.0, 1e-12);
  pid.Update(2.0, 2.0, 0.1);  // new target, zero error
  EXPECT_NEAR(pid.integral(), 1.0, 1e-12);
  pid.Reset();
  EXPECT_EQ(pid.integral(), 0.0);
  EXPECT_EQ(pid.Update(0.0, 0.0, 0.1), 0.0);
}

TEST(Pid, OptionalLimitsClamp) {
  Pid pid({100.0, 10.0, 0.0, 5.0, 0.2});
  EXPECT_DOUBLE_EQ(pid.Update(1.0, 0.0, 0.1), 5.0);
  EXPECT_GT(pid.last_terms().p, 5.0);  // the terms show what was asked for
  for (int i = 0; i < 10; ++i) pid.Update(1.0, 0.0, 0.1);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.2);
  EXPECT_DOUBLE_EQ(pid.Update(-1.0, 0.0, 0.1), -5.0);
}

TEST(Pid, GainsValidationNamesTheJoint) {
  PidGains g{1.0, -2.0, 0.0, {}, {}};
  try {
    g.Validate("leg2.knee");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("leg2.knee: ki"), std::string::npos) << e.what();
  }
}

TEST(Pid, ControllerUsesItsOwnJointAngle) {
  PidController c({1.0, 0.0, 0.0, {}, {}});
  JointInput in;
  in.leg_angle = {0.1, 0.2, 0.3};
  in.kind = JointKind::kKnee;
  in.target = 1.0;
  EXPECT_DOUBLE_EQ(c.Update(in), 0.7);
  EXPECT_EQ(c.Kind(), "pid");
}

}  // namespace
}  // namespace hexapod
