// Scene extraction: the robot's parts where forward kinematics puts them, controller kinds, feet,
// the ghost, the trail and the shared terrain.

#include "sim/render/scene.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "sim/control/lcnn_controller.hpp"

namespace hexapod::render {
namespace {

using Eigen::Vector3d;

// An LCNN controller with zero weights (torque 0): enough to change a joint's kind.
std::unique_ptr<JointController> ZeroLcnn() {
  LcnnModel m;
  m.net = Lcnn(LcnnShape{6, 2, 6.0});
  m.scaling.in_offset = Eigen::VectorXd::Zero(6);
  m.scaling.in_scale = Eigen::VectorXd::Ones(6);
  return std::make_unique<LcnnController>(m);
}

SegmentPose ToWorld(const SegmentPose& body, const SegmentPose& local) {
  return {body.position + body.orientation * local.position, body.orientation * local.orientation};
}

void ExpectSamePose(const SegmentPose& got, const SegmentPose& want, const std::string& what) {
  EXPECT_LT((got.position - want.position).norm(), 1e-6) << what;
  EXPECT_LT(got.orientation.angularDistance(want.orientation), 1e-6) << what;
}

TEST(RenderScene, SegmentsOfTheStartPoseAreWhereForwardKinematicsPutsThem) {
  const Scenario scenario;
  const Simulation sim(scenario);
  const Scene scene = ExtractScene(sim);

  // The start pose: every leg at the stance START angles, the body resting on its feet.
  const SegmentPose& body = scene.robot.body.pose;
  EXPECT_NEAR(body.position.x(), 0.0, 1e-9);
  EXPECT_NEAR(body.position.y(), 0.0, 1e-9);
  EXPECT_GT(body.position.z(), 0.05);
  const LegAngles start{DegToRad(scenario.gait.stance_start.hip1_deg),
                        DegToRad(scenario.gait.stance_start.hip2_deg),
                        DegToRad(scenario.gait.stance_start.knee_deg)};
  for (int leg = 0; leg < kLegCount; ++leg) {
    const LegKinematics k = scenario.robot.Leg(leg, start);
    const std::string name = "leg " + std::to_string(leg);
    ExpectSamePose(scene.robot.segments[JointIndex(leg, JointKind::kHip1)].pose,
                   ToWorld(body, k.coxa), name + " coxa");
    ExpectSamePose(scene.robot.segments[JointIndex(leg, JointKind::kHip2)].pose,
                   ToWorld(body, k.femur), name + " femur");
    ExpectSamePose(scene.robot.segments[JointIndex(leg, JointKind::kKnee)].pose,
                   ToWorld(body, k.tibia), name + " tibia");
    EXPECT_LT((scene.feet[leg].position_m - ToWorld(body, {k.foot, {}}).position).norm(), 1e-6)
        << name;
  }
}

TEST(RenderScene, ShapesFollowTheRobotSpec) {
  Scenario scenario;
  scenario.robot.femur_length_m = 0.3;
  const Scene scene = ExtractScene(Simulation(scenario));
  EXPECT_EQ(scene.robot.body.shape.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(scene.robot.body.shape.radius_m, scenario.robot.body_radius_m);
  EXPECT_DOUBLE_EQ(scene.robot.body.shape.length_m, scenario.robot.body_thickness_m);
  const Shape& coxa = scene.robot.segments[JointIndex(2, JointKind::kHip1)].shape;
  const Shape& femur = scene.robot.segments[JointIndex(2, JointKind::kHip2)].shape;
  const Shape& tibia = scene.robot.segments[JointIndex(2, JointKind::kKnee)].shape;
  EXPECT_EQ(coxa.kind, ShapeKind::kCylinder);
  EXPECT_DOUBLE_EQ(coxa.length_m, scenario.robot.coxa_length_m);
  EXPECT_EQ(femur.kind, ShapeKind::kCapsule);
  EXPECT_DOUBLE_EQ(femur.length_m, 0.3);
  EXPECT_EQ(tibia.kind, ShapeKind::kCapsule);
  EXPECT_DOUBLE_EQ(tibia.radius_m, scenario.robot.tibia_radius_m);
}

TEST(RenderScene, PhysicsPoseMatchesForwardKinematicsOfTheMeasuredAngles) {
  // Standing for 0.4 s the hinges have moved off the start angles under load; the physics pose
  // and the kinematic pose of the measured angles still agree. (Not in fast swings: there ODE's
  // soft joints let a knee part by centimetres, and a picture shows it.)
  Simulation sim{Scenario{}};
  while (sim.time_s() < 0.4) ASSERT_TRUE(sim.Step());
  const RobotPose pose = sim.Pose();
  const RobotPose fk =
      PoseFromJointAngles(sim.scenario().robot, pose.body.pose, sim.sensors().angle);
  double moved = 0.0;
  for (int j = 0; j < kJointCount; ++j) {
    moved = std::max(moved, std::abs(sim.sensors().angle[j] - sim.targets()[j]));
  }
  EXPECT_GT(moved, DegToRad(0.1)) << "the joints should sag under load";
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LT((pose.segments[j].pose.position - fk.segments[j].pose.position).norm(), 1e-3)
        << JointName(j);
    EXPECT_LT(pose.segments[j].pose.orientation.angularDistance(fk.segments[j].pose.orientation),
              1e-3)
        << JointName(j);
  }
}

TEST(RenderScene, GhostIsTheTargetPose) {
  Simulation sim{Scenario{}};
  while (sim.time_s() < 1.0) ASSERT_TRUE(sim.Step());  // walking: targets differ from angles
  EXPECT_FALSE(ExtractScene(sim).ghost.has_value());
  const Scene scene = ExtractScene(sim, {.ghost = true});
  ASSERT_TRUE(scene.ghost.has_value());
  const SegmentPose& body = scene.robot.body.pose;
  double largest_gap = 0.0;
  for (int leg = 0; leg < kLegCount; ++leg) {
    const int j = leg * kJointsPerLeg;
    const auto& t = sim.targets();
    const LegKinematics k = sim.scenario().robot.Leg(leg, {t[j], t[j + 1], t[j + 2]});
    ExpectSamePose(scene.ghost->segments[j + 2].pose, ToWorld(body, k.tibia),
                   "ghost tibia of leg " + std::to_string(leg));
    largest_gap = std::max(largest_gap, (scene.ghost->segments[j + 2].pose.position -
                                         scene.robot.segments[j + 2].pose.position)
                                            .norm());
  }
  EXPECT_GT(largest_gap, 0.01) << "some leg should be on its way to its target";
}

TEST(RenderScene, ControllerKindsFollowASwap) {
  Simulation sim{Scenario{}};
  for (ControllerKind k : ExtractScene(sim).controller) EXPECT_EQ(k, ControllerKind::kPid);
  const int joint = JointIndex(1, JointKind::kHip2);
  sim.controllers().RequestSwap(joint, ZeroLcnn());
  EXPECT_EQ(ExtractScene(sim).controller[joint], ControllerKind::kPid) << "not before the step";
  ASSERT_TRUE(sim.Step());
  const Scene scene = ExtractScene(sim);
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_EQ(scene.controller[j], j == joint ? ControllerKind::kLcnn : ControllerKind::kPid)
        << JointName(j);
  }
}

TEST(RenderScene, FeetCarryTheSensedForcesAndContacts) {
  Simulation sim{Scenario{}};
  while (sim.time_s() < 0.3) ASSERT_TRUE(sim.Step());  // standing on six feet
  const Scene scene = ExtractScene(sim);
  double fz = 0.0;
  for (int leg = 0; leg < kLegCount; ++leg) {
    EXPECT_TRUE(scene.feet[leg].contact) << leg;
    EXPECT_EQ(scene.feet[leg].force_n, sim.sensors().foot_force[leg]);
    fz += scene.feet[leg].force_n.z();
  }
  const double weight = sim.scenario().robot.TotalMassKg() * 9.81;
  EXPECT_NEAR(fz, weight, 0.1 * weight) << "the feet carry the robot (still settling)";
  EXPECT_EQ(scene.t_s, sim.time_s());
  EXPECT_EQ(scene.steps, sim.steps());
}

TEST(RenderTrail, KeepsPointsApartAndDropsTheOldest) {
  Trail trail(0.1, 3);
  trail.Add({0, 0, 0});
  trail.Add({0, 0.05, 0});  // too close to the last point
  trail.Add({0, 0.1, 0});
  trail.Add({0, 0.2, 0});
  trail.Add({0, std::nan(""), 0});  // ignored
  EXPECT_EQ(trail.size(), 3u);
  trail.Add({0, 0.35, 0});  // full: the oldest goes
  std::vector<Vector3d> points;
  trail.CopyTo(points);
  ASSERT_EQ(points.size(), 3u);
  EXPECT_DOUBLE_EQ(points[0].y(), 0.1);
  EXPECT_DOUBLE_EQ(points[2].y(), 0.35);
  trail.Clear();
  EXPECT_TRUE(trail.empty());
  EXPECT_THROW(Trail(0.1, 1), std::invalid_argument);
}

TEST(RenderScene, SourceFollowsTheWalkAndSharesTheTerrain) {
  Scenario scenario;
  scenario.terrain.kind = TerrainKind::kBoxes;
  Simulation sim(scenario);
  SceneSource source(sim, Trail(0.01, 1000));
  while (sim.time_s() < 3.0) {
    ASSERT_TRUE(sim.Step());
    source.Observe(sim);
  }
  const Scene a = source.Extract(sim);
  const Scene b = source.Extract(sim, {.trail = false});
  ASSERT_NE(a.terrain, nullptr);
  EXPECT_EQ(a.terrain, b.terrain) << "one shared copy, not one per frame";
  EXPECT_EQ(a.terrain->boxes.size(), sim.terrain().boxes.size());
  EXPECT_GT(a.trail.size(), 5u);
  EXPECT_TRUE(b.trail.empty());
  EXPECT_LT((a.trail.back() - sim.sensors().body_position).norm(), 0.011);
  EXPECT_EQ(ExtractScene(Simulation(Scenario{})).terrain, nullptr) << "flat ground: none";

  // A scene is a copy: the walk going on changes neither it nor its copies.
  const std::size_t kept = a.trail.size();
  Scene copy = a;
  copy.trail.clear();
  while (sim.time_s() < 4.0) {
    ASSERT_TRUE(sim.Step());
    source.Observe(sim);
  }
  EXPECT_EQ(a.trail.size(), kept);
  EXPECT_GT(source.Extract(sim).trail.size(), kept);
}

}  // namespace
}  // namespace hexapod::render
