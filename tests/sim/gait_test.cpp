#include <gtest/gtest.h>

#include "sim/gait/tripod_gait.hpp"

namespace hexapod {
namespace {

// Sensors that report every leg exactly at the given targets, with the given feet down.
SensorFrame AtTargets(const std::array<double, kJointCount>& targets,
                      std::array<bool, kLegCount> contact) {
  SensorFrame s;
  s.angle = targets;
  s.foot_contact = contact;
  return s;
}

TEST(TripodGait, StanceMidpointIsOnTheChordAtTheSameHeight) {
  const RobotSpec spec;
  const GaitParams params;
  const GaitPoint mid = SolveStanceMidpoint(spec, params);
  auto foot = [&](double h1, double h2, double k) {
    return spec.Leg(2, {DegToRad(h1), DegToRad(h2), DegToRad(k)}).foot;
  };
  const Eigen::Vector3d start = foot(20, 20, 20);
  const Eigen::Vector3d end = foot(-20, 20, 20);
  const Eigen::Vector3d at_mid = foot(0, mid.hip2_deg, mid.knee_deg);
  EXPECT_TRUE(at_mid.isApprox(0.5 * (start + end), 1e-9));
  // Reach from the Hip-1 axis shrinks to reach·cos 20°.
  const Eigen::Vector3d rim = spec.Leg(2, {}).hip1;
  EXPECT_NEAR((at_mid - rim).head<2>().norm(),
              (start - rim).head<2>().norm() * std::cos(DegToRad(20)), 1e-9);
  // The foot comes closer at the same height: the femur rises and the tibia tucks in.
  EXPECT_GT(mid.hip2_deg, 20.0);
  EXPECT_LT(mid.knee_deg, 20.0);
}

TEST(TripodGait, RejectsBadParams) {
  GaitParams p;
  p.tolerance_deg = 0.0;
  EXPECT_THROW(TripodGait(RobotSpec{}, p), std::invalid_argument);
  p = GaitParams{};
  p.stance_start.hip2_deg = std::nan("");
  EXPECT_THROW(TripodGait(RobotSpec{}, p), std::invalid_argument);
  p = GaitParams{};
  p.stance_mid_hip1_deg = 150;  // the leg turned away from its chord: out of reach
  EXPECT_THROW(TripodGait(RobotSpec{}, p), std::invalid_argument);
}

TEST(TripodGait, FollowsTheContactRules) {
  TripodGait gait(RobotSpec{}, GaitParams{});
  std::array<double, kJointCount> targets{};
  const std::array<bool, kLegCount> all_down{true, true, true, true, true, true};
  const std::array<bool, kLegCount> a_up{false, true, false, true, false, true};

  // Start: group A swings toward the lifted pose, group B to mid-stance.
  gait.Update(AtTargets(targets, all_down), targets);
  EXPECT_EQ(gait.swing_group(), TripodGroup::kA);
  EXPECT_EQ(gait.stage(), GaitStage::kLift);
  EXPECT_EQ(gait.phase(0), LegPhase::kSwing);
  EXPECT_EQ(gait.phase(1), LegPhase::kStance);
  EXPECT_NEAR(targets[JointIndex(0, JointKind::kHip2)], DegToRad(60), 1e-12);
  EXPECT_NEAR(targets[JointIndex(1, JointKind::kHip1)], 0.0, 1e-12);
  EXPECT_NEAR(targets[JointIndex(1, JointKind::kHip2)], DegToRad(gait.stance_mid().hip2_deg),
              1e-12);

  // One swing leg short of its target (by more than the tolerance): no transition.
  auto lifted = targets;
  lifted[JointIndex(4, JointKind::kKnee)] -= DegToRad(3);
  gait.Update(AtTargets(lifted, a_up), targets);
  EXPECT_EQ(gait.stage(), GaitStage::kLift);
  // Within tolerance on every swing leg: reach forward and down; stance legs finish the stroke.
  lifted[JointIndex(4, JointKind::kKnee)] += DegToRad(1.5);
  gait.Update(AtTargets(lifted, a_up), targets);
  EXPECT_EQ(gait.stage(), GaitStage::kPlace);
  EXPECT_NEAR(targets[JointIndex(0, JointKind::kHip1)], DegToRad(20), 1e-12);
  EXPECT_NEAR(targets[JointIndex(1, JointKind::kHip1)], DegToRad(-20), 1e-12);

  // Feet touch down one by one (touches are remembered); the swap waits for the last one.
  gait.Update(AtTargets(targets, {true, true, false, true, false, true}), targets);
  gait.Update(AtTargets(targets, {false, true, true, true, false, true}), targets);
  EXPECT_EQ(gait.swing_group(), TripodGroup::kA);
  EXPECT_EQ(gait.swaps(), 0);
  gait.Update(AtTargets(targets, {false, true, false, true, true, true}), targets);
  EXPECT_EQ(gait.swing_group(), TripodGroup::kB);
  EXPECT_EQ(gait.swaps(), 1);
  EXPECT_EQ(gait.stage(), GaitStage::kLift);
  EXPECT_EQ(gait.phase(0), LegPhase::kStance);
  EXPECT_NEAR(targets[JointIndex(1, JointKind::kHip2)], DegToRad(60), 1e-12);
}

TEST(TripodGait, LiveParamsChangeTheTargets) {
  TripodGait gait(RobotSpec{}, GaitParams{});
  GaitParams high;
  high.stance_start = {20, 5, 10};
  high.stance_end = {-20, 5, 10};
  gait.SetParams(high);
  std::array<double, kJointCount> targets{};
  gait.HoldStanceStart(targets);
  EXPECT_NEAR(targets[JointIndex(3, JointKind::kKnee)], DegToRad(10), 1e-12);
}

}  // namespace
}  // namespace hexapod
