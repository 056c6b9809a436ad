#pragma once
// The fitness functions of SPEC §7.2, as pure functions of plain per-step data (sim/evolve knows
// nothing of the simulation; sim/experiments/robot_evolution feeds them). Each states its range
// and direction. All are maximised.

#include <array>
#include <cstdint>

#include "sim/model/robot_spec.hpp"

namespace hexapod {

/// Standing, per joint: 1/(1 + |e|), e = target − angle in RADIANS (the unit of the code and of
/// the PID's error, SPEC §4.1). Range (0, 1], maximise; 1 on target, 0.9 at 0.111 rad (6.4°),
/// 0.5 at 1 rad. The all-PID stand (default preset, 5 s) scores 0.935–0.996 per joint: in
/// degrees the 0.9 target (0.11°) would be out of reach of the PID itself, whose stance settles
/// with errors of 0.2–4° (statically indeterminate six-foot stance, feet pinned by friction).
double StandingJointFitness(double error_rad);

/// Walking, global: the distance walked along +Y (m). Range: any real, maximise.
inline double WalkDistanceFitness(double distance_m) { return distance_m; }

/// Per-target form: 1/(1 + |target − value|). Range (0, 1], maximise; 1 on target. Used for the
/// walking distance against the PID walk's distance (m) and for the per-joint sub-fitnesses.
double TargetFitness(double value, double target);

/// Relative per-target form: 1/(1 + |target − value|/|target|), so that the per-joint values,
/// in degrees and metres, weigh alike. Range (0, 1], maximise; 0.5 when off by the target's own
/// size (for instance not moving at all). A zero target falls back to TargetFitness.
double RelativeTargetFitness(double value, double target);

/// A fall costs half of a positive fitness (a negative one stays as it is, so a fall never
/// helps). Applied to every joint's fitness and to the global one.
inline double FallPenalised(double fitness, bool fell) {
  return fell && fitness > 0.0 ? 0.5 * fitness : fitness;
}

/// What the walking sub-fitness needs of one step: the state after it, with the phase and load
/// that were in force during it.
struct WalkStepSample {
  std::array<double, kJointCount> angle_deg{};  ///< every joint's angle
  std::array<bool, kLegCount> swing{};          ///< the gait's phase of each leg
  std::array<bool, kLegCount> loaded{};         ///< the foot carries load (contact)
  /// Foot position relative to the body along the walking direction: foot y − body y (m).
  std::array<double, kLegCount> foot_forward_m{};
};

/// Per-joint walking sub-fitness (SPEC §7.2), accumulated step by step:
/// - Hip-1 earns its angle change while its leg swings and minus it while the leg is in stance
///   (degrees; a full ±20° stroke earns 40 per half-cycle);
/// - Hip-2 and the knee earn the foot's forward displacement relative to the body while the
///   foot is unloaded and its backward displacement while loaded (m).
/// Range: any real, maximise (a joint that strokes backwards earns negative values). The GA uses
/// RelativeTargetFitness(value, the same measure over the PID walk).
class WalkSubFitness {
 public:
  void Add(const WalkStepSample& sample);
  /// Value per joint so far (degrees for Hip-1, metres for Hip-2 and knee).
  const std::array<double, kJointCount>& Values() const { return values_; }

 private:
  bool started_ = false;
  WalkStepSample last_;
  std::array<double, kJointCount> values_{};
};

}  // namespace hexapod
