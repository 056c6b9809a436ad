#pragma once
// The single-limb experiments (SPEC §8.1): the core shared by `hexapod sweep`, `hexapod
// step-response` and their jobs — validation, the CSV files, the pictures, the summary.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/experiments/limb_experiments.hpp"

namespace hexapod::jobs {

// --- gain sweep ---------------------------------------------------------------------------------

/// Everything RunGainSweep needs checked; `kp_name` and `ki_name` name the grids in messages
/// ("--kp" for the CLI, "kp" for a job). Throws std::invalid_argument.
void ValidateSweepSpec(const GainSweepSpec& spec, const std::string& kp_name,
                       const std::string& ki_name);
/// The sweep CSV: kp, ki, kd, sum_sq_error, time_to_target_s (empty when never reached), one row
/// per pair in the sweep's order, shortest round-trip numbers.
std::string SweepCsv(const std::vector<GainSweepRow>& rows);
/// The lowest sum of squared error of a pair that did not diverge (the first row when every pair
/// diverged). `rows` must not be empty.
const GainSweepRow& BestSweepRow(const std::vector<GainSweepRow>& rows);
/// PNG heat map of the error surface over (Kp, Ki); diverged pairs are blank.
void DrawSweepHeatMap(const std::string& path, const GainSweepSpec& spec,
                      const std::vector<GainSweepRow>& rows);

// --- step response ------------------------------------------------------------------------------

/// The samples CSV: t_s, angle_deg, torque_nm, p_nm, i_nm, d_nm.
std::string StepResponseCsv(const std::vector<LimbSample>& samples);
/// The summary document (`hexapod step-response --json`): the summary keys and "run".
nlohmann::json StepResponseDocument(const LimbRunSpec& spec, const StepResponse& response);
/// PNG: the angle against the target, the torque and its P, I and D terms.
void DrawStepResponse(const std::string& path, const LimbRunSpec& spec,
                      const StepResponse& response);

}  // namespace hexapod::jobs
