#include "sim/experiments/limb_experiments.hpp"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace hexapod {

void LimbRunSpec::Validate() const {
  rig.Validate();
  gains.Validate("limb");
  if (!(seconds > 0.0 && seconds <= 3600.0)) {
    throw std::invalid_argument("seconds must be in (0, 3600], got " + std::to_string(seconds));
  }
  if (!std::isfinite(target_deg) || std::abs(target_deg) > 170.0) {
    throw std::invalid_argument("target_deg must be in [-170, 170], got " +
                                std::to_string(target_deg));
  }
  if (!(tolerance_deg > 0.0 && tolerance_deg < 90.0)) {
    throw std::invalid_argument("tolerance_deg must be in (0, 90), got " +
                                std::to_string(tolerance_deg));
  }
}

StepResponse RunStepResponse(const LimbRunSpec& spec, bool keep_samples) {
  spec.Validate();
  LimbRig rig(spec.rig);
  Pid pid(spec.gains);
  const double target = DegToRad(spec.target_deg);
  const double tol = DegToRad(spec.tolerance_deg);
  const double dt = spec.rig.dt_s;
  const auto steps = static_cast<long>(std::llround(spec.seconds / dt));
  const double direction = target >= 0.0 ? 1.0 : -1.0;

  StepResponse out;
  if (keep_samples) out.samples.reserve(static_cast<std::size_t>(steps) + 1);
  StepResponseSummary& s = out.summary;
  bool beyond = false;  // inside an excursion past the target
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    const double angle = rig.angle();
    if (!std::isfinite(angle)) {
      s.diverged = true;
      break;
    }
    const double e = target - angle;
    const bool inside = std::abs(e) < tol;
    if (inside && !s.time_to_target_s) s.time_to_target_s = t;
    if (!inside) s.settling_time_s.reset();
    if (inside && !s.settling_time_s) s.settling_time_s = t;
    const double past = -e * direction;  // > 0 beyond the target
    s.overshoot_deg = std::max(s.overshoot_deg, RadToDeg(past));
    if (past > tol && !beyond) ++s.overshoot_count;
    beyond = past > tol ? true : (past <= 0.0 ? false : beyond);
    s.final_angle_deg = RadToDeg(angle);

    // The last sample gets its torque too (what the next step would apply), for the record.
    const double torque = pid.Update(target, angle, dt);
    if (keep_samples) {
      const PidTerms& terms = pid.last_terms();
      out.samples.push_back({t, RadToDeg(angle), torque, terms.p, terms.i, terms.d});
    }
    if (k == steps) break;
    s.sum_sq_error += e * e;
    rig.Step(torque);
  }
  return out;
}

std::vector<double> GridAxis::Values() const {
  if (!std::isfinite(start) || !std::isfinite(stop) || !std::isfinite(step)) {
    throw std::invalid_argument("range: start, stop and step must be numbers");
  }
  if (!(step > 0.0)) throw std::invalid_argument("range: step must be > 0");
  if (stop < start) {
    throw std::invalid_argument("range: stop " + std::to_string(stop) + " is below start " +
                                std::to_string(start));
  }
  const double n = std::floor((stop - start) / step + 0.5) + 1.0;
  if (n > 1e6) throw std::invalid_argument("range: more than a million points");
  std::vector<double> v;
  v.reserve(static_cast<std::size_t>(n));
  // start + i·step, rounded to 12 significant digits: 0.1 + 2·0.1 reads as 0.3, not
  // 0.30000000000000004.
  for (int i = 0; i < static_cast<int>(n); ++i) {
    const double x = start + i * step;
    const double scale = std::pow(10.0, 11 - std::floor(std::log10(std::max(std::abs(x), 1e-300))));
    v.push_back(x == 0.0 ? 0.0 : std::round(x * scale) / scale);
  }
  return v;
}

ItemFn GainSweepItem(const GainSweepSpec& spec) {
  spec.run.Validate();
  const auto kps = std::make_shared<const std::vector<double>>(spec.kp.Values());
  const auto kis = std::make_shared<const std::vector<double>>(spec.ki.Values());
  for (double v : *kps) PidGains{v, 0.0, 0.0, {}, {}}.Validate("--kp");
  for (double v : *kis) PidGains{0.0, v, 0.0, {}, {}}.Validate("--ki");
  return [run = spec.run, kps, kis](std::size_t index, const ItemData&) {
    if (index >= kps->size() * kis->size()) {
      throw std::invalid_argument("sweep: no pair " + std::to_string(index));
    }
    LimbRunSpec r = run;
    r.gains.kp = (*kps)[index / kis->size()];
    r.gains.ki = (*kis)[index % kis->size()];
    const StepResponseSummary s = RunStepResponse(r, false).summary;
    return EncodeSweepRow(
        {r.gains.kp, r.gains.ki, r.gains.kd, s.sum_sq_error, s.time_to_target_s, s.diverged});
  };
}

ItemData EncodeSweepRow(const GainSweepRow& row) {
  return {row.kp,
          row.ki,
          row.kd,
          row.sum_sq_error,
          row.time_to_target_s.has_value() ? 1.0 : 0.0,
          row.time_to_target_s.value_or(0.0),
          row.diverged ? 1.0 : 0.0};
}

GainSweepRow DecodeSweepRow(const ItemData& v) {
  if (v.size() != kSweepRowNumbers) {
    throw std::invalid_argument("sweep row: expected " + std::to_string(kSweepRowNumbers) +
                                " numbers, got " + std::to_string(v.size()));
  }
  GainSweepRow row{v[0], v[1], v[2], v[3], std::nullopt, v[6] != 0.0};
  if (v[4] != 0.0) row.time_to_target_s = v[5];
  return row;
}

std::vector<GainSweepRow> RunGainSweep(const GainSweepSpec& spec, BatchEvaluator& evaluator,
                                       const ProgressFn& progress, const CancelToken* cancel) {
  const ItemFn item = GainSweepItem(spec);
  const std::size_t count = spec.kp.Values().size() * spec.ki.Values().size();
  std::vector<ItemData> results;
  std::vector<GainSweepRow> rows;
  if (!evaluator.Evaluate(count, {}, item, results, progress, cancel)) return rows;
  rows.reserve(count);
  for (const ItemData& r : results) rows.push_back(DecodeSweepRow(r));
  return rows;
}

std::vector<GainSweepRow> RunGainSweep(const GainSweepSpec& spec, int workers,
                                       const ProgressFn& progress, const CancelToken* cancel) {
  ThreadEvaluator threads(workers);
  return RunGainSweep(spec, threads, progress, cancel);
}

}  // namespace hexapod
