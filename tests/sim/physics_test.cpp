#include <gtest/gtest.h>

#include "sim/physics/hexapod_world.hpp"

namespace hexapod {
namespace {

// A robot floating in zero gravity, in the reference pose unless told otherwise.
InitialPose Floating(const LegAngles& legs = {}) {
  InitialPose pose;
  pose.body_position = {0.0, 0.0, 1.0};
  pose.rest_on_ground = false;
  pose.legs.fill(legs);
  return pose;
}

PhysicsConfig ZeroGravity() {
  PhysicsConfig c;
  c.gravity_z = 0.0;
  return c;
}

Eigen::Vector3d FootInBody(const SensorFrame& s, int leg) {
  return s.body_orientation.conjugate() * (s.foot_position[leg] - s.body_position);
}

TEST(HexapodWorld, InitialPoseReadsBackAsItsAngles) {
  const LegAngles stance{DegToRad(20), DegToRad(20), DegToRad(20)};
  HexapodWorld world(RobotSpec{}, ZeroGravity(), Floating(stance));
  SensorFrame s;
  world.ReadSensors(s);
  const RobotSpec spec;
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_NEAR(s.angle[JointIndex(leg, JointKind::kHip1)], stance.hip1, 1e-9);
    EXPECT_NEAR(s.angle[JointIndex(leg, JointKind::kHip2)], stance.hip2, 1e-9);
    EXPECT_NEAR(s.angle[JointIndex(leg, JointKind::kKnee)], stance.knee, 1e-9);
    EXPECT_TRUE(FootInBody(s, leg).isApprox(spec.Leg(leg, stance).foot, 1e-9)) << leg;
  }
  EXPECT_NEAR(s.center_of_mass.z(), 1.0 - 0.0, 0.2);
}

// Drive one joint with a small positive torque and watch where the foot goes, relative to the
// body: the physical check of SPEC §2's conventions (attach order and axes decide every sign).
TEST(HexapodWorld, PositiveTorqueMovesEachJointTheConventionalWay) {
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int k = 0; k < kJointsPerLeg; ++k) {
      const int joint = JointIndex(leg, static_cast<JointKind>(k));
      HexapodWorld world(RobotSpec{}, ZeroGravity(), Floating({0.0, DegToRad(20), DegToRad(20)}));
      SensorFrame before, after;
      world.ReadSensors(before);
      std::array<double, kJointCount> torques{};
      torques[joint] = 0.2;
      world.SetJointTorques(torques);
      for (int i = 0; i < 20; ++i) world.Step();
      world.ReadSensors(after);
      const std::string what = JointName(joint);
      EXPECT_GT(after.angle[joint] - before.angle[joint], DegToRad(1)) << what;
      const Eigen::Vector3d d = FootInBody(after, leg) - FootInBody(before, leg);
      const Eigen::Vector3d radial = RobotSpec{}.Leg(leg, {}).hip1.normalized();
      switch (static_cast<JointKind>(k)) {
        case JointKind::kHip1:
          EXPECT_GT(d.y(), 0.003) << what << ": the foot must swing toward +Y";
          break;
        case JointKind::kHip2:
          EXPECT_GT(d.z(), 0.003) << what << ": the femur must rise";
          break;
        case JointKind::kKnee:
          EXPECT_GT(d.dot(radial), 0.001) << what << ": the foot must move outward";
          EXPECT_GT(d.z(), 0.0) << what << ": and up";
          break;
      }
      EXPECT_NEAR(after.applied_torque[joint], 0.2, 1e-12);
    }
  }
}

TEST(HexapodWorld, FeetInTheAirFeelNoForce) {
  HexapodWorld world(RobotSpec{}, PhysicsConfig{}, Floating());
  for (int i = 0; i < 10; ++i) world.Step();
  SensorFrame s;
  world.ReadSensors(s);
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_EQ(s.foot_force[leg].norm(), 0.0);
    EXPECT_FALSE(s.foot_contact[leg]);
  }
  EXPECT_FALSE(s.body_ground_contact);
}

TEST(HexapodWorld, LyingBodyTouchesTheGround) {
  InitialPose pose;
  pose.legs.fill({0.0, 0.0, DegToRad(90)});
  HexapodWorld world(RobotSpec{}, PhysicsConfig{}, pose);
  for (int i = 0; i < 50; ++i) world.Step();
  SensorFrame s;
  world.ReadSensors(s);
  EXPECT_TRUE(s.body_ground_contact);
  EXPECT_NEAR(s.body_position.z(), 0.025, 0.002);
}

TEST(HexapodWorld, RejectsBadConfig) {
  PhysicsConfig c;
  c.dt_s = 0.0;
  EXPECT_THROW(HexapodWorld(RobotSpec{}, c, InitialPose{}), std::invalid_argument);
  c = PhysicsConfig{};
  c.contact.mu = -1;
  EXPECT_THROW(HexapodWorld(RobotSpec{}, c, InitialPose{}), std::invalid_argument);
}

TEST(Attitude, DecomposesYawPitchRoll) {
  using Eigen::AngleAxisd;
  const Eigen::Quaterniond q = AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                               AngleAxisd(0.2, Eigen::Vector3d::UnitX()) *
                               AngleAxisd(-0.1, Eigen::Vector3d::UnitY());
  const Attitude a = AttitudeOf(q);
  EXPECT_NEAR(a.yaw, 0.3, 1e-12);
  EXPECT_NEAR(a.pitch, 0.2, 1e-12);
  EXPECT_NEAR(a.roll, -0.1, 1e-12);
  EXPECT_NEAR(AttitudeOf(Eigen::Quaterniond(AngleAxisd(0.25, Eigen::Vector3d::UnitX()))).tilt, 0.25,
              1e-12);
}

}  // namespace
}  // namespace hexapod
