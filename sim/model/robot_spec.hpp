#pragma once
// The robot's geometry, masses and conventions (SPEC §2), and the names of its joints.
// Pure data and pure functions: no physics engine here.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hexapod {

inline constexpr int kLegCount = 6;
inline constexpr int kJointsPerLeg = 3;
inline constexpr int kJointCount = kLegCount * kJointsPerLeg;

/// The three hinges of a leg, from the body outwards.
enum class JointKind { kHip1 = 0, kHip2 = 1, kKnee = 2 };

/// Flat joint index 0..17: leg * 3 + kind.
constexpr int JointIndex(int leg, JointKind kind) {
  return leg * kJointsPerLeg + static_cast<int>(kind);
}
constexpr int LegOf(int joint) { return joint / kJointsPerLeg; }
constexpr JointKind KindOf(int joint) { return static_cast<JointKind>(joint % kJointsPerLeg); }

/// "hip1", "hip2", "knee".
std::string_view JointKindName(JointKind kind);
/// "leg3.knee" for joint 11.
std::string JointName(int joint);
/// Inverse of JointName; nullopt for anything else.
std::optional<int> ParseJointName(std::string_view name);
/// Joints a selector names, in index order: "leg1.hip1" → {3}; "leg1" or "leg1.*" → its three
/// joints; "hip1", "hip2" or "knee" → that joint on all six legs; "all" → every joint. Throws
/// std::invalid_argument naming the selector.
std::vector<int> SelectJoints(std::string_view selector);

/// Tripod groups: A = {0, 2, 4}, B = {1, 3, 5}.
enum class TripodGroup { kA = 0, kB = 1 };
constexpr TripodGroup GroupOf(int leg) { return leg % 2 == 0 ? TripodGroup::kA : TripodGroup::kB; }
inline constexpr std::array<std::array<int, 3>, 2> kGroupLegs{{{0, 2, 4}, {1, 3, 5}}};

/// One leg's three joint angles in radians, in the user-facing convention of SPEC §2.
struct LegAngles {
  double hip1 = 0.0;
  double hip2 = 0.0;
  double knee = 0.0;
};

/// World pose of one rigid segment: position of its centre and orientation.
struct SegmentPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

/// Where a leg's parts are for given joint angles, in the frame of the body.
struct LegKinematics {
  Eigen::Vector3d hip1;  ///< Hip-1 axis point (on the rim)
  Eigen::Vector3d hip2;  ///< Hip-2 axis point (coxa end)
  Eigen::Vector3d knee;  ///< knee axis point (femur end)
  Eigen::Vector3d foot;  ///< tibia tip (lowest point of the rounded foot in the reference pose)
  Eigen::Vector3d hip1_axis, hip2_axis, knee_axis;  ///< unit axes, sign per the convention
  /// Segment frames: local +Z runs along the segment from its proximal joint outwards.
  SegmentPose coxa, femur, tibia;
};

/// Geometry and masses of the hexapod (defaults of SPEC §2). Segment radii are not given by the
/// study; 0.02 m is this project's choice.
struct RobotSpec {
  double body_radius_m = 0.5;
  double body_thickness_m = 0.05;
  double body_mass_kg = 6.0;
  double coxa_length_m = 0.1;
  double coxa_radius_m = 0.02;
  double coxa_mass_kg = 0.2;
  double femur_length_m = 0.25;
  double femur_radius_m = 0.02;
  double femur_mass_kg = 0.2;
  double tibia_length_m = 0.25;  ///< knee axis to foot tip, including the rounded end
  double tibia_radius_m = 0.02;
  double tibia_mass_kg = 0.2;

  double TotalMassKg() const;
  /// Direction of leg i in the horizontal plane, from +X toward +Y: 120° − 60°·i (radians).
  static double LegAngle(int leg);
  /// +1 for legs on the right (x > 0) whose Hip-1 turns about +Z, −1 for the left ones: mirrored
  /// so that a positive Hip-1 angle always swings the leg toward +Y.
  static double Hip1Sign(int leg);
  /// Forward kinematics of leg `leg` in the body frame (body centre at the origin, Z up).
  LegKinematics Leg(int leg, const LegAngles& angles) const;
  /// Throws std::invalid_argument naming the first non-positive or non-finite field.
  void Validate() const;
};

/// Two-link inverse kinematics in a leg's vertical plane: the Hip-2 and knee angles that put the
/// foot at `radial_m` outwards from and `height_m` above (negative: below) the Hip-2 axis. Picks
/// the branch with |knee| < 90°. Returns nullopt when the point is out of reach.
std::optional<std::array<double, 2>> SolveLegPlaneIk(const RobotSpec& spec, double radial_m,
                                                     double height_m);

constexpr double DegToRad(double deg) { return deg * 0.017453292519943295; }
constexpr double RadToDeg(double rad) { return rad * 57.29577951308232; }

}  // namespace hexapod
