#pragma once
// The single-limb experiments of SPEC §8.1: a PID step response on the limb rig, and the gain
// sweep that runs one per (Kp, Ki) pair. Pure functions of their spec.

#include <optional>
#include <vector>

#include "sim/control/pid.hpp"
#include "sim/experiments/evaluator.hpp"
#include "sim/experiments/parallel.hpp"
#include "sim/physics/limb_rig.hpp"

namespace hexapod {

struct LimbRunSpec {
  LimbRigSpec rig;
  PidGains gains{6.0, 9.0, 0.1, {}, {}};
  double seconds = 6.0;
  double target_deg = 45.0;    ///< lift outward from hanging
  double tolerance_deg = 2.0;  ///< "reached" when |error| is below this

  /// Throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// One sample per step, at t = k·dt: the angle then, and the torque the PID computed from it
/// (applied during the next step), split into its terms.
struct LimbSample {
  double t_s = 0.0;
  double angle_deg = 0.0;
  double torque_nm = 0.0;
  double p_nm = 0.0, i_nm = 0.0, d_nm = 0.0;
};

struct StepResponseSummary {
  std::optional<double> time_to_target_s;  ///< first time |error| < tolerance
  double overshoot_deg = 0.0;              ///< furthest excursion past the target (0 if none)
  int overshoot_count = 0;  ///< separate excursions past the target by more than the tolerance
  std::optional<double> settling_time_s;  ///< from then on |error| < tolerance to the end
  double sum_sq_error = 0.0;              ///< Σ e² over the steps, e in radians (rad²)
  double final_angle_deg = 0.0;
  bool diverged = false;  ///< non-finite angle: the run stopped there
};

struct StepResponse {
  std::vector<LimbSample> samples;  ///< empty unless asked for
  StepResponseSummary summary;
};

/// Runs the rig from hanging still for spec.seconds. Never throws after validation.
StepResponse RunStepResponse(const LimbRunSpec& spec, bool keep_samples = true);

/// Inclusive grid axis start, start + step, ..., up to stop (within half a step).
struct GridAxis {
  double start = 0.1, stop = 10.2, step = 0.1;
  /// Throws std::invalid_argument: empty or reversed range, step <= 0, more than 1e6 points.
  std::vector<double> Values() const;
};

struct GainSweepSpec {
  LimbRunSpec run;  ///< everything but Kp and Ki
  GridAxis kp, ki;
};

struct GainSweepRow {
  double kp = 0.0, ki = 0.0, kd = 0.0;
  double sum_sq_error = 0.0;
  std::optional<double> time_to_target_s;
  bool diverged = false;
};

/// Every (Kp, Ki) pair, Kp outer and Ki inner: row = i_kp · n_ki + i_ki, whatever `workers`.
/// Each pair starts from a fresh rig hanging still. Returns an empty vector when cancelled.
std::vector<GainSweepRow> RunGainSweep(const GainSweepSpec& spec, int workers,
                                       const ProgressFn& progress = {},
                                       const CancelToken* cancel = nullptr);
/// The same sweep with its pairs evaluated by `evaluator` (a remote one runs GainSweepItem of
/// this spec): the same rows. Returns an empty vector when stopped before the end.
std::vector<GainSweepRow> RunGainSweep(const GainSweepSpec& spec, BatchEvaluator& evaluator,
                                       const ProgressFn& progress = {},
                                       const CancelToken* cancel = nullptr);

/// One pair of the sweep as a batch item: no input, index = row, result EncodeSweepRow of its
/// row. Validates the spec (throws std::invalid_argument).
ItemFn GainSweepItem(const GainSweepSpec& spec);
/// A row as numbers (kSweepRowNumbers of them) and back, bit for bit. DecodeSweepRow throws
/// std::invalid_argument for a vector of another size.
inline constexpr std::size_t kSweepRowNumbers = 7;
ItemData EncodeSweepRow(const GainSweepRow& row);
GainSweepRow DecodeSweepRow(const ItemData& numbers);

}  // namespace hexapod
