#include "sim/gait/tripod_gait.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace hexapod {

std::string_view LegPhaseName(LegPhase phase) {
  return phase == LegPhase::kStance ? "stance" : "swing";
}

void GaitParams::Validate() const {
  const std::pair<const char*, const GaitPoint*> points[] = {
      {"stance_start", &stance_start}, {"stance_end", &stance_end}, {"swing_mid", &swing_mid}};
  for (const auto& [name, p] : points) {
    for (double v : {p->hip1_deg, p->hip2_deg, p->knee_deg}) {
      if (!std::isfinite(v) || std::abs(v) > 180.0) {
        throw std::invalid_argument(std::string("gait.") + name +
                                    ": angles must be finite degrees in [-180, 180], got " +
                                    std::to_string(v));
      }
    }
  }
  if (!std::isfinite(stance_mid_hip1_deg) || std::abs(stance_mid_hip1_deg) > 180.0) {
    throw std::invalid_argument("gait.stance_mid_hip1_deg must be in [-180, 180]");
  }
  if (!(tolerance_deg > 0.0 && tolerance_deg <= 45.0)) {
    throw std::invalid_argument("gait.tolerance_deg must be in (0, 45], got " +
                                std::to_string(tolerance_deg));
  }
}

GaitPoint SolveStanceMidpoint(const RobotSpec& robot, const GaitParams& params) {
  // Leg 2 points along +X; every leg has the same geometry in its own frame.
  auto foot = [&](const GaitPoint& p) {
    return robot.Leg(2, {DegToRad(p.hip1_deg), DegToRad(p.hip2_deg), DegToRad(p.knee_deg)}).foot;
  };
  const Eigen::Vector3d mid = 0.5 * (foot(params.stance_start) + foot(params.stance_end));
  const LegKinematics at_mid = robot.Leg(2, {DegToRad(params.stance_mid_hip1_deg), 0.0, 0.0});
  // Horizontal reach of the midpoint from the Hip-2 axis, and its height relative to it.
  const Eigen::Vector3d rel = mid - at_mid.hip2;
  const double radial = std::hypot(rel.x(), rel.y());
  const auto ik = SolveLegPlaneIk(robot, radial, rel.z());
  if (!ik) {
    throw std::invalid_argument("gait: the stance midpoint (" + std::to_string(radial) +
                                " m out, " + std::to_string(rel.z()) +
                                " m up from Hip-2) is out of reach");
  }
  return {params.stance_mid_hip1_deg, RadToDeg((*ik)[0]), RadToDeg((*ik)[1])};
}

TripodGait::TripodGait(const RobotSpec& robot, const GaitParams& params) : robot_(robot) {
  SetParams(params);
  swing_ = params.first_swing;
}

void TripodGait::SetParams(const GaitParams& params) {
  params.Validate();
  stance_mid_ = SolveStanceMidpoint(robot_, params);
  params_ = params;
}

std::array<double, 3> TripodGait::ToRad(const GaitPoint& p) {
  return {DegToRad(p.hip1_deg), DegToRad(p.hip2_deg), DegToRad(p.knee_deg)};
}

LegPhase TripodGait::phase(int leg) const {
  return GroupOf(leg) == swing_ ? LegPhase::kSwing : LegPhase::kStance;
}

void TripodGait::HoldStanceStart(std::array<double, kJointCount>& targets) const {
  const auto q = ToRad(params_.stance_start);
  for (int leg = 0; leg < kLegCount; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j) targets[leg * kJointsPerLeg + j] = q[j];
  }
}

void TripodGait::Update(const SensorFrame& s, std::array<double, kJointCount>& targets) {
  const auto& swing_legs = kGroupLegs[static_cast<int>(swing_)];
  if (stage_ == GaitStage::kLift) {
    // Rule 3: once every swing leg has reached its lifted targets, reach forward and down.
    const auto lifted = ToRad(params_.swing_mid);
    const double tol = DegToRad(params_.tolerance_deg);
    bool all_reached = true;
    for (int leg : swing_legs) {
      for (int j = 0; j < kJointsPerLeg; ++j) {
        all_reached = all_reached && std::abs(lifted[j] - s.angle[leg * kJointsPerLeg + j]) < tol;
      }
    }
    if (all_reached) {
      stage_ = GaitStage::kPlace;
      touched_.fill(false);
    }
  } else {
    // Rule 4: the stance group may not lift off before every swing foot is down again.
    bool all_down = true;
    for (int leg : swing_legs) {
      touched_[leg] = touched_[leg] || s.foot_contact[leg];
      all_down = all_down && touched_[leg];
    }
    if (all_down) {
      swing_ = swing_ == TripodGroup::kA ? TripodGroup::kB : TripodGroup::kA;
      stage_ = GaitStage::kLift;
      ++swaps_;
    }
  }
  WriteTargets(targets);
}

void TripodGait::WriteTargets(std::array<double, kJointCount>& targets) const {
  const bool lift = stage_ == GaitStage::kLift;
  const GaitPoint stance_mid{params_.stance_mid_hip1_deg, stance_mid_.hip2_deg,
                             stance_mid_.knee_deg};
  const auto swing_target = ToRad(lift ? params_.swing_mid : params_.stance_start);
  const auto stance_target = ToRad(lift ? stance_mid : params_.stance_end);
  for (int leg = 0; leg < kLegCount; ++leg) {
    const auto& q = phase(leg) == LegPhase::kSwing ? swing_target : stance_target;
    for (int j = 0; j < kJointsPerLeg; ++j) targets[leg * kJointsPerLeg + j] = q[j];
  }
}

}  // namespace hexapod
