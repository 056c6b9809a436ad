#include "sim/control/controller_set.hpp"

#include <gtest/gtest.h>

namespace hexapod {
namespace {

const PidGains& GainsOf(ControllerSet& set, int joint) {
  return dynamic_cast<PidController&>(set.at(joint)).pid().gains();
}

TEST(ControllerSet, PresetsFillEverySlot) {
  ControllerSet study(PresetGains("study"));
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(GainsOf(study, j).kp, 6.0);
    EXPECT_EQ(GainsOf(study, j).ki, 9.0);
    EXPECT_EQ(GainsOf(study, j).kd, 0.1);
  }
  EXPECT_THROW(PresetGains("nope"), std::invalid_argument);
}

TEST(ControllerSet, SwapTakesEffectOnlyAtTheStepBoundary) {
  ControllerSet set(PresetGains("study"));
  set.RequestSwap(4, std::make_unique<PidController>(PidGains{1.0, 0.0, 0.0, {}, {}}));
  EXPECT_EQ(GainsOf(set, 4).kp, 6.0);  // still the old one
  EXPECT_TRUE(set.HasPending());
  EXPECT_EQ(set.ApplyPending(), 1);
  EXPECT_EQ(GainsOf(set, 4).kp, 1.0);
  EXPECT_EQ(GainsOf(set, 5).kp, 6.0);
  EXPECT_FALSE(set.HasPending());
}

TEST(ControllerSet, GainChangeKeepsTheIntegral) {
  ControllerSet set(PresetGains("study"));
  JointInput in;
  in.target = 1.0;
  in.dt_s = 0.1;
  for (int i = 0; i < 5; ++i) set.at(0).Update(in);
  auto& pid = dynamic_cast<PidController&>(set.at(0)).pid();
  const double integral = pid.integral();
  ASSERT_GT(integral, 0.4);
  set.RequestGains(0, {12.0, 18.0, 0.2, {}, {}});
  set.ApplyPending();
  EXPECT_EQ(&dynamic_cast<PidController&>(set.at(0)).pid(), &pid);  // same controller
  EXPECT_EQ(pid.gains().kp, 12.0);
  EXPECT_EQ(pid.integral(), integral);
  EXPECT_THROW(set.RequestGains(0, {-1.0, 0.0, 0.0, {}, {}}), std::invalid_argument);
}

TEST(ControllerSet, CopiesAreIndependent) {
  ControllerSet a(PresetGains("study"));
  ControllerSet b = a;
  b.RequestGains(3, {1.0, 1.0, 1.0, {}, {}});
  b.ApplyPending();
  EXPECT_EQ(GainsOf(a, 3).kp, 6.0);
  EXPECT_EQ(GainsOf(b, 3).kp, 1.0);
}

TEST(ControllerRegistry, CreatesPidAndRejectsUnknownKinds) {
  auto& registry = ControllerRegistry::Instance();
  auto c = registry.Create("pid", "18,27,0.3", 0);
  EXPECT_EQ(c->Kind(), "pid");
  EXPECT_EQ(dynamic_cast<PidController&>(*c).pid().gains().ki, 27.0);
  EXPECT_THROW(registry.Create("magic", "", 0), std::invalid_argument);
  EXPECT_THROW(registry.Create("pid", "1,2", 0), std::invalid_argument);
  EXPECT_THROW(registry.Create("pid", "1,2,3,4,5,6", 0), std::invalid_argument);
  EXPECT_THROW(registry.Create("pid", "1,2,3,", 0), std::invalid_argument);
  EXPECT_THROW(registry.Create("pid", "1,2,3,0", 0), std::invalid_argument);  // limit must be > 0
  auto limited = registry.Create("pid", "1,2,3,4,0.5", 0);
  EXPECT_EQ(dynamic_cast<PidController&>(*limited).pid().gains().torque_limit, 4.0);
  EXPECT_EQ(dynamic_cast<PidController&>(*limited).pid().gains().integral_limit, 0.5);
  EXPECT_THROW(registry.Create("pid", "1,nan,3", 0), std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
