// `hexapod simulate`: one walk (or stand) from the CLI, with CSV recording and gait metrics.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "api/json_codec.hpp"
#include "server/cli/command.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/run_record.hpp"
#include "server/cli/terrain_spec.hpp"
#include "sim/engine/recorder.hpp"

namespace hexapod::cli {
namespace {

struct SimulateOptions {
  double seconds = 40.0;
  std::string preset = "default";
  std::uint32_t seed = 1;
  std::string solver = "step";
  int quick_iterations = 20;
  double dt_s = 0.005;
  double contact_threshold_n = PhysicsConfig{}.contact_threshold_n;
  std::string start = "stand";
  double stand_s = -1.0;
  bool no_walk = false;
  std::string gait_file;
  std::string terrain = "flat";
  std::vector<std::string> joints;
  std::string csv;
  std::string metrics;
  int every = 1;
};

Scenario BuildScenario(const SimulateOptions& o) {
  Scenario s;
  s.preset = o.preset;
  s.physics.seed = o.seed;
  s.physics.solver = o.solver == "quick" ? Solver::kQuick : Solver::kStep;
  s.physics.quick_iterations = o.quick_iterations;
  s.physics.dt_s = o.dt_s;
  s.physics.contact_threshold_n = o.contact_threshold_n;
  s.start = o.start == "lying" ? StartPose::kLying : StartPose::kStand;
  s.stand_s = o.stand_s;
  s.walk = !o.no_walk;
  s.terrain = ParseTerrainSpec(o.terrain);
  if (!o.gait_file.empty()) {
    std::ifstream in(o.gait_file);
    if (!in) throw std::invalid_argument("cannot read gait file '" + o.gait_file + "'");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.gait = api::GaitParamsFromJson(api::ParseJson(text, o.gait_file));
  }
  s.Validate();
  return s;
}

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

nlohmann::json SimulateRecord(const SimulateOptions& o, const Scenario& s) {
  return RunRecord("simulate", {{"seconds", o.seconds},
                                {"seed", s.physics.seed},
                                {"preset", s.preset},
                                {"start", StartPoseName(s.start)},
                                {"stand_s", s.StandSeconds()},
                                {"walk", s.walk},
                                {"joints", o.joints},
                                {"terrain", FormatTerrainSpec(s.terrain)},
                                {"physics", api::ToJson(s.physics)},
                                {"gait", api::ToJson(s.gait)}});
}

int RunSimulate(const SimulateOptions& o) {
  // Validate everything before touching any output file.
  Scenario scenario;
  std::vector<JointAssignment> assignments;
  std::unique_ptr<Simulation> sim;
  try {
    scenario = BuildScenario(o);
    for (const auto& j : o.joints) assignments.push_back(ParseJointAssignment(j));
    sim = std::make_unique<Simulation>(scenario);
    ApplyJointAssignments(assignments, sim->controllers());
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
  if (recorder) recorder->Record(*sim);
  const GaitMetrics m = RunWalk(*sim, o.seconds, [&](const Simulation& s) {
    if (recorder) recorder->Record(s);
    if (o.seconds > 3.0) progress.Update(s.time_s());
  });
  progress.Finish();

  nlohmann::json doc = api::ToJson(m);
  doc["run"] = SimulateRecord(o, scenario);
  doc["completed"] = !sim->divergence().has_value();
  doc["divergence"] = sim->divergence() ? nlohmann::json{{"t_s", sim->divergence()->t_s},
                                                         {"reason", sim->divergence()->reason}}
                                        : nlohmann::json(nullptr);
  if (recorder) recorder->Flush();
  if (metrics_file) metrics_file->stream() << doc.dump(2) << '\n';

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
  app->add_option("--preset", o->preset, "PID gain preset")
      ->capture_default_str()
      ->check(CLI::IsMember(PresetNames()));
  app->add_option("--seed", o->seed, "Seed of the run (ODE's RNG)")->capture_default_str();
  app->add_option("--solver", o->solver, "ODE solver: step (exact) or quick (iterative)")
      ->capture_default_str()
      ->check(CLI::IsMember({"step", "quick"}));
  app->add_option("--quick-iterations", o->quick_iterations, "Iterations of the quick solver")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app->add_option("--dt", o->dt_s, "Time step (s)")
      ->capture_default_str()
      ->check(CLI::Range(1e-4, 0.05));
  app->add_option("--contact-threshold", o->contact_threshold_n,
                  "A foot is in contact when its vertical force exceeds this (N)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app->add_option("--start", o->start, "Start pose: stand, or lying on the ground")
      ->capture_default_str()
      ->check(CLI::IsMember({"stand", "lying"}));
  app->add_option("--stand-seconds", o->stand_s,
                  "Hold the stance pose this long before walking (default 0.5 s, 3 s from lying)")
      ->check(CLI::Range(0.0, 3600.0));
  app->add_flag("--no-walk", o->no_walk, "Only stand: hold the stance START pose");
  app->add_option("--gait", o->gait_file, "Gait table as JSON (docs/data.md)")
      ->check(CLI::ExistingFile);
  app->add_option("--terrain", o->terrain,
                  "Ground: flat, boxes:height=0.03,seed=4, heightfield:height=0.03,seed=4, "
                  "slope:deg=5 (docs/terrain.md)")
      ->capture_default_str();
  app->add_option("--joint", o->joints,
                  "Joint controller, e.g. leg1.hip1=pid:18,27,0.3 (legN.*, all select several)");
  app->add_option("--csv", o->csv, "Write one CSV row per recorded step");
  app->add_option("--metrics", o->metrics, "Write gait metrics and the run record as JSON");
  app->add_option("--every", o->every, "Record every N-th step")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  return {app, [o] { return RunSimulate(*o); }};
}

}  // namespace hexapod::cli
