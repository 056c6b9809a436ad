// `hexapod simulate`: one walk (or stand) from the CLI, with CSV recording and gait metrics.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "server/cli/command.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/walk_options.hpp"
#include "server/jobs/simulate_job.hpp"

namespace hexapod::cli {
namespace {

struct SimulateOptions {
  double seconds = 40.0;
  WalkOptions walk;
  std::string csv;
  std::string metrics;
  int every = 1;
};

void PrintMetrics(const GaitMetrics& m, std::FILE* out) {
  auto row = [&](const char* name, double v, const char* unit) {
    std::fprintf(out, "  %-24s %12.4f  %s\n", name, v, unit);
  };
  std::fprintf(out, "Gait metrics (steady part from %.2f s of %.2f s)\n", m.steady_start_s,
               m.duration_s);
  row("distance", m.distance_m, "m (+Y, whole run)");
  row("speed", m.speed_m_per_min, "m/min");
  row("lateral drift", m.lateral_drift_m_per_m, "m per m walked");
  row("heading change", m.heading_change_deg, "deg");
  row("cycle period", m.cycle_period_s, "s");
  row("cycle period CV", m.cycle_period_cv, "");
  row("touchdown spread", m.touchdown_spread_s, "s");
  if (m.time_to_stable_s) {
    row("time to stable gait", *m.time_to_stable_s, "s");
  } else {
    std::fprintf(out, "  %-24s %12s\n", "time to stable gait", "never");
  }
  row("min body height", m.min_body_height_m, "m");
  row("mean body height", m.mean_body_height_m, "m");
  row("max tilt", m.max_tilt_deg, "deg");
  std::fprintf(out, "  %-24s %12s", "fell", m.fell ? "YES" : "no");
  if (m.fall_time_s) std::fprintf(out, "  (first body contact at %.2f s)", *m.fall_time_s);
  std::fputc('\n', out);
  row("mean |torque|", m.mean_abs_torque_nm, "N·m");
  row("energy per metre", m.energy_j_per_m, "J/m");
  std::fprintf(out, "  %-24s", "stance load per leg");
  for (double f : m.stance_load_n) std::fprintf(out, " %6.1f", f);
  std::fprintf(out, "  N\n");
}

int RunSimulate(const SimulateOptions& o) {
  // Validate everything before touching any output file.
  Scenario scenario;
  std::unique_ptr<Simulation> sim;
  try {
    scenario = BuildScenario(o.walk);
    sim = BuildWalk(o.walk, scenario);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod simulate: %s\n", e.what());
    return kExitBadInput;
  }

  std::unique_ptr<PendingFile> csv_file, metrics_file;
  std::unique_ptr<CsvRecorder> recorder;
  try {
    if (!o.csv.empty()) {
      csv_file = std::make_unique<PendingFile>(o.csv);
      recorder = std::make_unique<CsvRecorder>(csv_file->stream(), o.every);
    }
    if (!o.metrics.empty()) metrics_file = std::make_unique<PendingFile>(o.metrics);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod simulate: %s\n", e.what());
    return kExitBadInput;
  }

  ProgressBar progress("simulate", o.seconds, "s");
  const jobs::SimulateOutcome out = jobs::RunSimulation(
      *sim, o.seconds, recorder.get(), jobs::SimulateRecord(o.seconds, o.walk.joints, scenario),
      [&](const Simulation& s) {
        if (o.seconds > 3.0) progress.Update(s.time_s());
      });
  progress.Finish();
  const GaitMetrics& m = out.metrics;
  if (metrics_file) metrics_file->stream() << out.document.dump(2) << '\n';

  if (const auto& d = sim->divergence()) {
    std::fprintf(stderr, "hexapod simulate: diverged at t = %.3f s: %s\n", d->t_s,
                 d->reason.c_str());
    if (csv_file)
      std::fprintf(stderr, "  partial recording kept in %s\n", csv_file->partial_path().c_str());
    if (metrics_file) {
      std::fprintf(stderr, "  partial metrics kept in %s\n", metrics_file->partial_path().c_str());
    }
    return kExitDiverged;
  }
  if (csv_file) csv_file->Commit();
  if (metrics_file) metrics_file->Commit();
  PrintMetrics(m, stdout);
  return kExitOk;
}

}  // namespace

Command AddSimulateCommand(CLI::App& root) {
  auto o = std::make_shared<SimulateOptions>();
  CLI::App* app =
      root.add_subcommand("simulate", "Run one walk (or stand) and report gait metrics");
  app->add_option("--seconds", o->seconds, "Simulated duration")
      ->capture_default_str()
      ->check(CLI::Range(0.005, 3600.0));
  AddWalkOptions(*app, o->walk);
  app->add_option("--csv", o->csv, "Write one CSV row per recorded step");
  app->add_option("--metrics", o->metrics, "Write gait metrics and the run record as JSON");
  app->add_option("--every", o->every, "Record every N-th step")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  return {app, [o] { return RunSimulate(*o); }};
}

}  // namespace hexapod::cli
