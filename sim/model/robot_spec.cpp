#include "sim/model/robot_spec.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace hexapod {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

// Frame whose columns are (x, y, z), as a quaternion.
Quaterniond FrameOf(const Vector3d& x, const Vector3d& y, const Vector3d& z) {
  Matrix3d m;
  m.col(0) = x;
  m.col(1) = y;
  m.col(2) = z;
  return Quaterniond(m).normalized();
}

}  // namespace

std::string_view JointKindName(JointKind kind) {
  switch (kind) {
    case JointKind::kHip1:
      return "hip1";
    case JointKind::kHip2:
      return "hip2";
    case JointKind::kKnee:
      return "knee";
  }
  return "?";
}

std::string JointName(int joint) {
  return "leg" + std::to_string(LegOf(joint)) + "." + std::string(JointKindName(KindOf(joint)));
}

std::optional<int> ParseJointName(std::string_view name) {
  if (name.size() < 6 || name.substr(0, 3) != "leg" || name[4] != '.') return std::nullopt;
  const int leg = name[3] - '0';
  if (leg < 0 || leg >= kLegCount) return std::nullopt;
  const std::string_view kind = name.substr(5);
  for (int k = 0; k < kJointsPerLeg; ++k) {
    if (kind == JointKindName(static_cast<JointKind>(k))) {
      return JointIndex(leg, static_cast<JointKind>(k));
    }
  }
  return std::nullopt;
}

double RobotSpec::TotalMassKg() const {
  return body_mass_kg + kLegCount * (coxa_mass_kg + femur_mass_kg + tibia_mass_kg);
}

double RobotSpec::LegAngle(int leg) { return DegToRad(120.0 - 60.0 * leg); }

double RobotSpec::Hip1Sign(int leg) {
  // A positive turn about +Z moves the foot along (−sin φ, cos φ): toward +Y when cos φ > 0.
  return std::cos(LegAngle(leg)) > 0.0 ? 1.0 : -1.0;
}

LegKinematics RobotSpec::Leg(int leg, const LegAngles& q) const {
  const double phi = LegAngle(leg);
  const Vector3d z = Vector3d::UnitZ();
  const Vector3d u(std::cos(phi), std::sin(phi), 0.0);  // radial, reference pose
  const Vector3d t = z.cross(u);                        // tangent, counter-clockwise

  LegKinematics k;
  k.hip1_axis = Hip1Sign(leg) * z;
  const AngleAxisd r1(q.hip1, k.hip1_axis);
  const Vector3d radial = r1 * u;
  // u × Z: a positive turn about it lifts a radial femur and swings a hanging tibia outwards.
  k.hip2_axis = radial.cross(z);
  k.knee_axis = k.hip2_axis;
  const AngleAxisd r2(q.hip2, k.hip2_axis);
  const AngleAxisd r3(q.hip2 + q.knee, k.hip2_axis);

  k.hip1 = body_radius_m * u;
  k.hip2 = k.hip1 + coxa_length_m * radial;
  const Vector3d femur_dir = r2 * radial;
  k.knee = k.hip2 + femur_length_m * femur_dir;
  const Vector3d tibia_dir = r3 * (-z);
  k.foot = k.knee + tibia_length_m * tibia_dir;

  // Reference frames (local Z along the segment), then the joint rotations.
  const Quaterniond coxa_ref = FrameOf(t, z, u);
  const Quaterniond tibia_ref = FrameOf(t, u, -z);
  k.coxa = {k.hip1 + 0.5 * coxa_length_m * radial, Quaterniond(r1) * coxa_ref};
  k.femur = {k.hip2 + 0.5 * femur_length_m * femur_dir,
             Quaterniond(r2) * Quaterniond(r1) * coxa_ref};
  k.tibia = {k.knee + 0.5 * tibia_length_m * tibia_dir,
             Quaterniond(r3) * Quaterniond(r1) * tibia_ref};
  return k;
}

void RobotSpec::Validate() const {
  const std::pair<const char*, double> fields[] = {
      {"body_radius_m", body_radius_m},   {"body_thickness_m", body_thickness_m},
      {"body_mass_kg", body_mass_kg},     {"coxa_length_m", coxa_length_m},
      {"coxa_radius_m", coxa_radius_m},   {"coxa_mass_kg", coxa_mass_kg},
      {"femur_length_m", femur_length_m}, {"femur_radius_m", femur_radius_m},
      {"femur_mass_kg", femur_mass_kg},   {"tibia_length_m", tibia_length_m},
      {"tibia_radius_m", tibia_radius_m}, {"tibia_mass_kg", tibia_mass_kg},
  };
  for (const auto& [name, value] : fields) {
    if (!std::isfinite(value) || value <= 0.0) {
      throw std::invalid_argument(std::string("robot.") + name +
                                  " must be a positive number, got " + std::to_string(value));
    }
  }
  if (tibia_length_m <= 2.0 * tibia_radius_m || femur_length_m <= 2.0 * femur_radius_m) {
    throw std::invalid_argument("robot: femur and tibia must be longer than their diameter");
  }
}

std::optional<std::array<double, 2>> SolveLegPlaneIk(const RobotSpec& spec, double radial_m,
                                                     double height_m) {
  // Foot = L1·(cos a, sin a) + L2·(sin(a+k), −cos(a+k)) in the (radial, up) plane. Its squared
  // length gives sin k; the rest is a rotation of (L1 + L2 sin k, −L2 cos k) by a.
  const double l1 = spec.femur_length_m;
  const double l2 = spec.tibia_length_m;
  const double d2 = radial_m * radial_m + height_m * height_m;
  const double sin_k = (d2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  if (!std::isfinite(sin_k) || sin_k < -1.0 || sin_k > 1.0) return std::nullopt;
  const double knee = std::asin(sin_k);
  const double a = l1 + l2 * sin_k;
  const double b = l2 * std::cos(knee);
  const double hip2 = std::atan2(height_m, radial_m) - std::atan2(-b, a);
  return std::array<double, 2>{std::remainder(hip2, 2.0 * std::numbers::pi), knee};
}

std::vector<int> SelectJoints(std::string_view selector) {
  std::vector<int> joints;
  if (selector == "all") {
    for (int j = 0; j < kJointCount; ++j) joints.push_back(j);
    return joints;
  }
  if (const auto j = ParseJointName(selector)) return {*j};
  std::string_view leg = selector;
  if (leg.size() == 6 && leg.substr(4) == ".*") leg = leg.substr(0, 4);
  if (leg.size() == 4 && leg.substr(0, 3) == "leg" && leg[3] >= '0' && leg[3] < '0' + kLegCount) {
    for (int k = 0; k < kJointsPerLeg; ++k) joints.push_back((leg[3] - '0') * kJointsPerLeg + k);
    return joints;
  }
  for (int k = 0; k < kJointsPerLeg; ++k) {
    if (selector == JointKindName(static_cast<JointKind>(k))) {
      for (int l = 0; l < kLegCount; ++l) joints.push_back(l * kJointsPerLeg + k);
      return joints;
    }
  }
  throw std::invalid_argument("unknown joint selector '" + std::string(selector) +
                              "' (a joint like leg1.hip1, a leg like leg1, a kind hip1, hip2 or "
                              "knee, or all)");
}

}  // namespace hexapod
