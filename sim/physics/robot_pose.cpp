#include "sim/physics/robot_pose.hpp"

namespace hexapod {

RobotPose RobotShapes(const RobotSpec& robot) {
  RobotPose pose;
  pose.body.shape = {ShapeKind::kCylinder, robot.body_radius_m, robot.body_thickness_m};
  for (int leg = 0; leg < kLegCount; ++leg) {
    pose.segments[JointIndex(leg, JointKind::kHip1)].shape = {
        ShapeKind::kCylinder, robot.coxa_radius_m, robot.coxa_length_m};
    pose.segments[JointIndex(leg, JointKind::kHip2)].shape = {
        ShapeKind::kCapsule, robot.femur_radius_m, robot.femur_length_m};
    pose.segments[JointIndex(leg, JointKind::kKnee)].shape = {
        ShapeKind::kCapsule, robot.tibia_radius_m, robot.tibia_length_m};
  }
  return pose;
}

RobotPose PoseFromJointAngles(const RobotSpec& robot, const SegmentPose& body,
                              const std::array<double, kJointCount>& angles) {
  RobotPose pose = RobotShapes(robot);
  pose.body.pose = body;
  const auto to_world = [&](const SegmentPose& local) {
    return SegmentPose{body.position + body.orientation * local.position,
                       body.orientation * local.orientation};
  };
  for (int leg = 0; leg < kLegCount; ++leg) {
    const int j = leg * kJointsPerLeg;
    const LegKinematics k = robot.Leg(leg, {angles[j], angles[j + 1], angles[j + 2]});
    pose.segments[j].pose = to_world(k.coxa);
    pose.segments[j + 1].pose = to_world(k.femur);
    pose.segments[j + 2].pose = to_world(k.tibia);
  }
  return pose;
}

}  // namespace hexapod
