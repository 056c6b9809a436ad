#pragma once
// The tripod gait of SPEC §5: per-joint targets from a phase table, coordinated only through
// foot contact, with the stance midpoint solved by inverse kinematics at run time.

#include <array>
#include <optional>
#include <string_view>

#include "sim/model/robot_spec.hpp"
#include "sim/physics/sensors.hpp"

namespace hexapod {

/// One row of the target table, in degrees (the user-facing unit).
struct GaitPoint {
  double hip1_deg = 0.0;
  double hip2_deg = 0.0;
  double knee_deg = 0.0;
};

struct GaitParams {
  GaitPoint stance_start{20.0, 20.0, 20.0};  ///< = swing END
  GaitPoint stance_end{-20.0, 20.0, 20.0};   ///< = swing START
  GaitPoint swing_mid{0.0, 60.0, 60.0};      ///< foot lifted
  double stance_mid_hip1_deg = 0.0;          ///< Hip-2 and knee there come from the IK
  double tolerance_deg = 2.0;                ///< "target reached" when |e| is below this
  TripodGroup first_swing = TripodGroup::kA;

  /// Throws std::invalid_argument naming the bad field (non-finite, tolerance <= 0, ...).
  void Validate() const;
};

enum class LegPhase { kStance, kSwing };
std::string_view LegPhaseName(LegPhase phase);

/// The two halves of a step: swing legs lift while stance legs pass mid-stroke, then swing legs
/// reach forward and down while stance legs finish the stroke.
enum class GaitStage { kLift, kPlace };

/// Target generator and contact-based coordinator. Owned by the simulation thread.
class TripodGait {
 public:
  /// Throws std::invalid_argument when the params are bad or the stance midpoint is out of reach.
  TripodGait(const RobotSpec& robot, const GaitParams& params);

  /// Live tuning: new table and tolerance from the next Update(); the stage is kept.
  void SetParams(const GaitParams& params);
  const GaitParams& params() const { return params_; }
  /// Hip-2 and knee of the stance midpoint (degrees), as solved by the IK.
  const GaitPoint& stance_mid() const { return stance_mid_; }

  /// Advances the coordination from this step's sensors and writes all 18 targets (radians).
  void Update(const SensorFrame& sensors, std::array<double, kJointCount>& targets);

  /// Fills targets with the stance START pose on every leg (stand-up, holding still).
  void HoldStanceStart(std::array<double, kJointCount>& targets) const;

  LegPhase phase(int leg) const;
  GaitStage stage() const { return stage_; }
  TripodGroup swing_group() const { return swing_; }
  /// Number of completed half-cycles (group swaps).
  int swaps() const { return swaps_; }

 private:
  static std::array<double, 3> ToRad(const GaitPoint& p);
  void WriteTargets(std::array<double, kJointCount>& targets) const;

  RobotSpec robot_;
  GaitParams params_;
  GaitPoint stance_mid_;
  TripodGroup swing_ = TripodGroup::kA;
  GaitStage stage_ = GaitStage::kLift;
  std::array<bool, kLegCount> touched_{};  // swing legs that touched down during kPlace
  int swaps_ = 0;
};

/// Hip-2/knee (degrees) that put the foot, at Hip-1 = hip1_mid_deg, at the midpoint of the chord
/// between its stance START and END positions and at the same height. Throws when out of reach.
GaitPoint SolveStanceMidpoint(const RobotSpec& robot, const GaitParams& params);

}  // namespace hexapod
