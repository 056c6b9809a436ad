// `hexapod step-response`: one PID step response on the single-limb rig, with its P, I, D terms.

#include <cstdio>
#include <memory>

#include "server/cli/command.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/jobs/limb_jobs.hpp"
#include "sim/experiments/limb_experiments.hpp"

namespace hexapod::cli {
namespace {

struct StepResponseOptions {
  double kp = 6.0, ki = 9.0, kd = 0.1;
  double seconds = 6.0;
  double target_deg = 45.0;
  double tolerance_deg = 2.0;
  bool no_gravity = false;
  std::string csv, json, picture;
};

int RunStepResponseCommand(const StepResponseOptions& o) {
  LimbRunSpec spec;
  spec.gains = {o.kp, o.ki, o.kd, {}, {}};
  spec.seconds = o.seconds;
  spec.target_deg = o.target_deg;
  spec.tolerance_deg = o.tolerance_deg;
  if (o.no_gravity) spec.rig.gravity_z = 0.0;
  std::unique_ptr<PendingFile> csv, json;
  try {
    spec.Validate();
    if (!o.csv.empty()) csv = std::make_unique<PendingFile>(o.csv);
    if (!o.json.empty()) json = std::make_unique<PendingFile>(o.json);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod step-response: %s\n", e.what());
    return kExitBadInput;
  }

  const StepResponse r = RunStepResponse(spec);
  const StepResponseSummary& s = r.summary;
  const nlohmann::json doc = jobs::StepResponseDocument(spec, r);
  if (csv) {
    csv->stream() << jobs::StepResponseCsv(r.samples);
    csv->Commit();
  }
  if (json) {
    json->stream() << doc.dump(2) << '\n';
    json->Commit();
  }
  std::printf("Step response, Kp %g Ki %g Kd %g, target %g deg\n", o.kp, o.ki, o.kd, o.target_deg);
  const auto opt = [](const std::optional<double>& v) {
    return v ? std::to_string(*v).substr(0, 6) + " s" : std::string("never");
  };
  std::printf(
      "  time to target   %s\n  overshoot        %.3f deg (%d excursions)\n"
      "  settling time    %s\n  sum of e^2       %.4f rad^2\n  final angle      %.3f deg\n",
      opt(s.time_to_target_s).c_str(), s.overshoot_deg, s.overshoot_count,
      opt(s.settling_time_s).c_str(), s.sum_sq_error, s.final_angle_deg);
  if (s.diverged) std::printf("  DIVERGED: the angle became non-finite\n");
  if (const int rc = WriteOptionalPicture("step-response", o.picture,
                                          [&] { jobs::DrawStepResponse(o.picture, spec, r); });
      rc != kExitOk) {
    return rc;
  }
  return s.diverged ? kExitDiverged : kExitOk;
}

}  // namespace

Command AddStepResponseCommand(CLI::App& root) {
  auto o = std::make_shared<StepResponseOptions>();
  CLI::App* app =
      root.add_subcommand("step-response", "One PID step response on the single lifted limb");
  app->add_option("--kp", o->kp, "N m/rad")->capture_default_str();
  app->add_option("--ki", o->ki, "N m/(rad s)")->capture_default_str();
  app->add_option("--kd", o->kd, "N m s/rad")->capture_default_str();
  app->add_option("--seconds", o->seconds, "Simulated time")->capture_default_str();
  app->add_option("--target-deg", o->target_deg, "Target, lifted outward from hanging")
      ->capture_default_str();
  app->add_option("--tolerance-deg", o->tolerance_deg, "Reached when |error| is below this")
      ->capture_default_str();
  app->add_flag("--no-gravity", o->no_gravity, "Switch gravity off (analytic checks)");
  app->add_option("--csv", o->csv, "CSV: t_s, angle_deg, torque_nm, p_nm, i_nm, d_nm");
  app->add_option("--json", o->json, "JSON summary and run record");
  app->add_option("--picture", o->picture, "PNG: angle, torque and its P, I, D terms");
  return {app, [o] { return RunStepResponseCommand(*o); }};
}

}  // namespace hexapod::cli
