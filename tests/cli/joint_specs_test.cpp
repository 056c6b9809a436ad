// `--joint SELECTOR=KIND:ARGS`: selectors, assignment parsing, and queued controller swaps.

#include "server/cli/joint_specs.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace hexapod {
namespace {

using cli::ApplyJointAssignments;
using cli::JointAssignment;
using cli::ParseJointAssignment;
using cli::ParseJointSelector;

const PidGains& GainsAt(ControllerSet& set, int joint) {
  auto* pid = dynamic_cast<PidController*>(&set.at(joint));
  if (pid == nullptr) throw std::logic_error("joint " + std::to_string(joint) + " is not a PID");
  return pid->pid().gains();
}

void ExpectGains(ControllerSet& set, int joint, double kp, double ki, double kd) {
  const PidGains& g = GainsAt(set, joint);
  EXPECT_DOUBLE_EQ(g.kp, kp) << "joint " << joint;
  EXPECT_DOUBLE_EQ(g.ki, ki) << "joint " << joint;
  EXPECT_DOUBLE_EQ(g.kd, kd) << "joint " << joint;
}

// Expects ApplyJointAssignments to throw std::invalid_argument naming the option text.
void ExpectApplyError(const std::string& option) {
  ControllerSet set;
  const JointAssignment a = ParseJointAssignment(option);
  try {
    ApplyJointAssignments({a}, set);
    FAIL() << "no error for " << option;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(option), std::string::npos)
        << "message '" << e.what() << "' does not name " << option;
  }
}

TEST(JointSpecs, SelectorsNameJoints) {
  EXPECT_EQ(ParseJointSelector("leg3.knee"), std::vector<int>{11});
  EXPECT_EQ(ParseJointSelector("leg0.hip1"), std::vector<int>{0});
  EXPECT_EQ(ParseJointSelector("leg5.hip2"), std::vector<int>{16});
  EXPECT_EQ(ParseJointSelector("leg3.*"), (std::vector<int>{9, 10, 11}));
  EXPECT_EQ(ParseJointSelector("leg0.*"), (std::vector<int>{0, 1, 2}));
  std::vector<int> all;
  for (int j = 0; j < kJointCount; ++j) all.push_back(j);
  EXPECT_EQ(ParseJointSelector("all"), all);
}

TEST(JointSpecs, BadSelectorsThrow) {
  for (const char* bad : {"leg6.hip1", "leg1.ankle", "leg6", "", "leg6.*", "leg1.", "leg1.*x",
                          "leg10.hip1", "Leg1.hip1", "leg1.hip1 ", "ALL", "leg-.hip1"}) {
    EXPECT_THROW(ParseJointSelector(bad), std::invalid_argument) << "'" << bad << "'";
  }
}

TEST(JointSpecs, LegAndKindSelectorsAsTheServerTakesThem) {
  EXPECT_EQ(ParseJointSelector("leg1"), (std::vector<int>{3, 4, 5}));
  EXPECT_EQ(ParseJointSelector("hip2"), (std::vector<int>{1, 4, 7, 10, 13, 16}));
}

TEST(JointSpecs, ParsesAssignment) {
  const JointAssignment a = ParseJointAssignment("leg2.*=pid:18,27,0.3");
  EXPECT_EQ(a.joints, (std::vector<int>{6, 7, 8}));
  EXPECT_EQ(a.kind, "pid");
  EXPECT_EQ(a.args, "18,27,0.3");
  EXPECT_EQ(a.text, "leg2.*=pid:18,27,0.3");
  const JointAssignment no_args = ParseJointAssignment("leg1.knee=pid");
  EXPECT_EQ(no_args.kind, "pid");
  EXPECT_EQ(no_args.args, "");
}

TEST(JointSpecs, BadAssignmentsThrow) {
  EXPECT_THROW(ParseJointAssignment("leg1.hip1"), std::invalid_argument);  // missing '='
  EXPECT_THROW(ParseJointAssignment("leg1.hip1pid:1,2,3"), std::invalid_argument);
  EXPECT_THROW(ParseJointAssignment("leg1.hip1="), std::invalid_argument);  // missing kind
  EXPECT_THROW(ParseJointAssignment("leg1.hip1=:1,2,3"), std::invalid_argument);
  EXPECT_THROW(ParseJointAssignment("leg9.hip1=pid:1,2,3"), std::invalid_argument);
  EXPECT_THROW(ParseJointAssignment("=pid:1,2,3"), std::invalid_argument);
  try {
    ParseJointAssignment("leg1.hip1:pid");
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("leg1.hip1:pid"), std::string::npos) << e.what();
  }
}

TEST(JointSpecs, SwapsTakeEffectOnlyAfterApplyPending) {
  ControllerSet set;
  const PidGains before = GainsAt(set, 11);
  ASSERT_NE(before.kp, 7.0);
  ApplyJointAssignments({ParseJointAssignment("leg3.knee=pid:7,8,0.9")}, set);
  EXPECT_TRUE(set.HasPending());
  EXPECT_DOUBLE_EQ(GainsAt(set, 11).kp, before.kp);
  EXPECT_EQ(set.ApplyPending(), 1);
  EXPECT_FALSE(set.HasPending());
  ExpectGains(set, 11, 7.0, 8.0, 0.9);
  // The neighbours keep their gains.
  ControllerSet reference;
  for (int j : {9, 10, 12}) {
    const PidGains& g = GainsAt(reference, j);
    ExpectGains(set, j, g.kp, g.ki, g.kd);
  }
}

TEST(JointSpecs, SelectorsFanOutToEveryJoint) {
  ControllerSet set;
  ApplyJointAssignments({ParseJointAssignment("all=pid:1,2,3")}, set);
  EXPECT_EQ(set.ApplyPending(), kJointCount);
  for (int j = 0; j < kJointCount; ++j) ExpectGains(set, j, 1.0, 2.0, 3.0);
}

TEST(JointSpecs, OptionalPidLimits) {
  ControllerSet set;
  ApplyJointAssignments({ParseJointAssignment("leg4.hip1=pid:1,2,3,4.5,0.25")}, set);
  set.ApplyPending();
  const PidGains& g = GainsAt(set, 12);
  EXPECT_DOUBLE_EQ(g.kd, 3.0);
  ASSERT_TRUE(g.torque_limit.has_value());
  EXPECT_DOUBLE_EQ(*g.torque_limit, 4.5);
  ASSERT_TRUE(g.integral_limit.has_value());
  EXPECT_DOUBLE_EQ(*g.integral_limit, 0.25);
}

TEST(JointSpecs, LaterAssignmentOverridesEarlier) {
  ControllerSet set;
  ControllerSet reference;
  ApplyJointAssignments(
      {ParseJointAssignment("leg2.*=pid:1,1,1"), ParseJointAssignment("leg2.hip2=pid:5,6,0.7")},
      set);
  set.ApplyPending();
  ExpectGains(set, 6, 1.0, 1.0, 1.0);
  ExpectGains(set, 7, 5.0, 6.0, 0.7);
  ExpectGains(set, 8, 1.0, 1.0, 1.0);
  const PidGains& untouched = GainsAt(reference, 9);
  ExpectGains(set, 9, untouched.kp, untouched.ki, untouched.kd);

  // Order decides, not specificity: the wider selector given last wins.
  ApplyJointAssignments(
      {ParseJointAssignment("leg2.hip2=pid:5,6,0.7"), ParseJointAssignment("leg2.*=pid:1,1,1")},
      set);
  set.ApplyPending();
  ExpectGains(set, 7, 1.0, 1.0, 1.0);
}

TEST(JointSpecs, BadControllerArgumentsThrowWithOptionText) {
  ExpectApplyError("leg1.hip1=pid:1,2");
  ExpectApplyError("leg1.hip1=pid:a,b,c");
  ExpectApplyError("leg1.hip1=pid:-1,0,0");
  ExpectApplyError("leg1.hip1=pid:1,2,3,4,5,6");
  ExpectApplyError("leg1.hip1=pid:1,2,3,0");
  ExpectApplyError("leg1.hip1=pid:1,,3");
  ExpectApplyError("leg1.hip1=pid");
  ExpectApplyError("leg1.*=foo:1");
  ExpectApplyError("all=foo:1");
}

TEST(JointSpecs, OneBadOptionLeavesTheSetUntouched) {
  ControllerSet set(PresetGains("study"));
  EXPECT_THROW(ApplyJointAssignments({ParseJointAssignment("leg0.hip1=pid:1,1,1"),
                                      ParseJointAssignment("leg0.knee=pid:1,x,1")},
                                     set),
               std::invalid_argument);
  EXPECT_FALSE(set.HasPending());
}

TEST(JointSpecs, UnknownJointMessageQuotesTheOption) {
  try {
    ParseJointAssignment("leg9.hip1=pid:1,2,3");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--joint 'leg9.hip1=pid:1,2,3'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace hexapod
