// SPEC §7.2's fitness functions.

#include "sim/evolve/fitness.hpp"

#include <cmath>

namespace hexapod {

double StandingJointFitness(double error_rad) { return 1.0 / (1.0 + std::abs(error_rad)); }

double TargetFitness(double value, double target) { return 1.0 / (1.0 + std::abs(target - value)); }

double RelativeTargetFitness(double value, double target) {
  if (target == 0.0) return TargetFitness(value, target);
  return 1.0 / (1.0 + std::abs(target - value) / std::abs(target));
}

void WalkSubFitness::Add(const WalkStepSample& sample) {
  if (started_) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      // A sample's phase and load are those in force during the step that led to it, so they
      // decide the sign of that step's motion.
      const int hip1 = JointIndex(leg, JointKind::kHip1);
      const double d_hip1 = sample.angle_deg[hip1] - last_.angle_deg[hip1];
      values_[hip1] += sample.swing[leg] ? d_hip1 : -d_hip1;
      const double d_foot = sample.foot_forward_m[leg] - last_.foot_forward_m[leg];
      const double earned = sample.loaded[leg] ? -d_foot : d_foot;
      values_[JointIndex(leg, JointKind::kHip2)] += earned;
      values_[JointIndex(leg, JointKind::kKnee)] += earned;
    }
  }
  last_ = sample;
  started_ = true;
}

}  // namespace hexapod
