#pragma once
// The same walk twice — all PID, then with some joints on other controllers — and how the
// swapped joints' behaviour differs (SPEC §6, "use in walking").

#include <map>
#include <memory>
#include <vector>

#include "sim/engine/simulation.hpp"

namespace hexapod {

/// How closely series b follows series a (same sampling).
struct SeriesComparison {
  double correlation = 0.0;  ///< Pearson, over the samples both runs have
  double rms_difference = 0.0;
  /// Shift of b relative to a (s) that best correlates them, within ±max lag; > 0: b lags a.
  /// Keep max lag under half a gait cycle (0.7 s): a cycle later the signals match again.
  double phase_lag_s = 0.0;
};
SeriesComparison CompareSeries(const std::vector<double>& a, const std::vector<double>& b,
                               double dt_s, double max_lag_s = 0.3);

/// The same signal averaged over the gait cycle: each cycle of the joint's leg (touchdown to
/// touchdown) in the second half of each run is resampled onto kProfileBins phase bins and the
/// cycles are averaged. Comparing the two mean profiles asks "does the joint move the same way
/// through a step?" regardless of small differences in cycle period, which make the raw time
/// series drift out of phase over a long walk.
struct ProfileComparison {
  static constexpr int kProfileBins = 100;
  double correlation = 0.0;
  double rms_difference = 0.0;
  int baseline_cycles = 0, swapped_cycles = 0;
  std::vector<double> baseline_profile, swapped_profile;
};

struct JointComparison {
  SeriesComparison angle, torque, foot_fz;
  ProfileComparison angle_profile, torque_profile, foot_fz_profile;
  std::vector<double> baseline_angle_deg, swapped_angle_deg;  ///< per step, for pictures
  std::vector<double> baseline_torque_nm, swapped_torque_nm;
  std::vector<double> baseline_fz_n, swapped_fz_n;
};

struct WalkComparison {
  GaitMetrics baseline, swapped;
  std::optional<Divergence> swapped_divergence;
  std::map<int, JointComparison> joints;  ///< by joint index
  double dt_s = 0.0;
};

/// Runs `scenario` for `seconds` twice: as is, and with `swaps` installed before the first step.
/// Every swapped joint is compared; both runs' metrics are reported. A swapped run that
/// diverges is compared over the steps it made.
WalkComparison CompareWalks(const Scenario& scenario, double seconds,
                            const std::vector<std::pair<int, const JointController*>>& swaps);

}  // namespace hexapod
