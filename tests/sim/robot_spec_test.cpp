#include "sim/model/robot_spec.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace hexapod {
namespace {

constexpr double kTol = 1e-12;

TEST(RobotSpec, DefaultsMatchTheStudy) {
  const RobotSpec spec;
  EXPECT_NEAR(spec.TotalMassKg(), 9.6, kTol);
  EXPECT_NO_THROW(spec.Validate());
}

TEST(RobotSpec, ValidateNamesTheBadField) {
  RobotSpec spec;
  spec.femur_mass_kg = -1.0;
  try {
    spec.Validate();
    FAIL() << "expected a throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("femur_mass_kg"), std::string::npos) << e.what();
  }
  spec = RobotSpec{};
  spec.body_radius_m = std::nan("");
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
}

TEST(RobotSpec, LegPlacementFollowsTheNumbering) {
  const RobotSpec spec;
  const double expected_deg[kLegCount] = {120, 60, 0, -60, -120, 180};
  for (int leg = 0; leg < kLegCount; ++leg) {
    const Eigen::Vector3d rim = spec.Leg(leg, {}).hip1;
    EXPECT_NEAR(rim.norm(), 0.5, kTol);
    EXPECT_NEAR(std::remainder(RadToDeg(std::atan2(rim.y(), rim.x())) - expected_deg[leg], 360.0),
                0.0, 1e-9)
        << "leg " << leg;
  }
  EXPECT_EQ(GroupOf(0), TripodGroup::kA);
  EXPECT_EQ(GroupOf(3), TripodGroup::kB);
}

TEST(RobotSpec, ReferencePoseIsRadialWithTibiaDown) {
  const RobotSpec spec;
  for (int leg = 0; leg < kLegCount; ++leg) {
    const LegKinematics k = spec.Leg(leg, {});
    const Eigen::Vector3d u = k.hip1.normalized();
    EXPECT_TRUE(k.foot.isApprox(0.85 * u - 0.25 * Eigen::Vector3d::UnitZ(), 1e-12)) << leg;
    // Segment frames: local +Z along the segment, from the proximal joint outwards.
    EXPECT_TRUE((k.femur.orientation * Eigen::Vector3d::UnitZ()).isApprox(u, 1e-12));
    EXPECT_TRUE((k.tibia.orientation * Eigen::Vector3d::UnitZ())
                    .isApprox(-Eigen::Vector3d::UnitZ(), 1e-12));
  }
}

TEST(RobotSpec, StanceGeometryMatchesTheSpec) {
  const RobotSpec spec;
  // (Hip-2, knee) = (20°, 20°): foot 0.25·sin 50° − 0.25·sin 20° below the Hip-2 axis.
  const LegKinematics crouch = spec.Leg(2, {0.0, DegToRad(20), DegToRad(20)});
  EXPECT_NEAR(crouch.hip2.z() - crouch.foot.z(),
              0.25 * std::sin(DegToRad(50)) - 0.25 * std::sin(DegToRad(20)), 1e-12);
  EXPECT_NEAR(crouch.hip2.z() - crouch.foot.z(), 0.106, 5e-4);
  const LegKinematics upright = spec.Leg(2, {0.0, DegToRad(5), DegToRad(10)});
  EXPECT_NEAR(upright.hip2.z() - upright.foot.z(), 0.22, 5e-3);
}

// The user-facing meaning of each angle, on every leg (kinematics; physics_test checks ODE).
TEST(RobotSpec, SignConventionsHoldOnEveryLeg) {
  const RobotSpec spec;
  const double d = DegToRad(5);
  for (int leg = 0; leg < kLegCount; ++leg) {
    const LegAngles base{0.0, DegToRad(20), DegToRad(20)};
    const LegKinematics k0 = spec.Leg(leg, base);
    const Eigen::Vector3d u = k0.hip1.normalized();
    // Hip-1 positive: the foot swings toward the walking direction +Y.
    const LegKinematics k1 = spec.Leg(leg, {d, base.hip2, base.knee});
    EXPECT_GT(k1.foot.y() - k0.foot.y(), 0.01) << "leg " << leg;
    // Hip-2 positive: the femur rises.
    const LegKinematics k2 = spec.Leg(leg, {0.0, base.hip2 + d, base.knee});
    EXPECT_GT(k2.knee.z() - k0.knee.z(), 0.01) << "leg " << leg;
    // Knee positive: the foot moves outward and up.
    const LegKinematics k3 = spec.Leg(leg, {0.0, base.hip2, base.knee + d});
    EXPECT_GT((k3.foot - k0.foot).dot(u), 0.01) << "leg " << leg;
    EXPECT_GT(k3.foot.z() - k0.foot.z(), 0.001) << "leg " << leg;
  }
}

TEST(RobotSpec, LegPlaneIkInvertsTheKinematics) {
  const RobotSpec spec;
  for (const auto& [h2, kn] : {std::pair{20.0, 20.0}, {5.0, 10.0}, {-10.0, 45.0}, {30.0, -15.0}}) {
    const LegKinematics k = spec.Leg(2, {0.0, DegToRad(h2), DegToRad(kn)});
    const auto ik = SolveLegPlaneIk(spec, k.foot.x() - k.hip2.x(), k.foot.z() - k.hip2.z());
    ASSERT_TRUE(ik.has_value());
    EXPECT_NEAR(RadToDeg((*ik)[0]), h2, 1e-9);
    EXPECT_NEAR(RadToDeg((*ik)[1]), kn, 1e-9);
  }
  EXPECT_FALSE(SolveLegPlaneIk(spec, 0.6, 0.0).has_value());  // longer than the leg
}

TEST(RobotSpec, JointNamesRoundTrip) {
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(ParseJointName(JointName(j)), j);
  EXPECT_EQ(JointName(11), "leg3.knee");
  EXPECT_FALSE(ParseJointName("leg6.hip1"));
  EXPECT_FALSE(ParseJointName("leg1.ankle"));
  EXPECT_FALSE(ParseJointName("leg1"));
}

}  // namespace
}  // namespace hexapod
