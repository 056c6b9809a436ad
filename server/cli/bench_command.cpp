// `hexapod bench`: microseconds per step of the physics alone and of the whole pipeline.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "server/cli/command.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/run_record.hpp"
#include "sim/control/lcnn_controller.hpp"
#include "sim/engine/recorder.hpp"
#include "sim/learn/trainer.hpp"

namespace hexapod::cli {
namespace {

struct BenchOptions {
  double seconds = 20.0;
  std::vector<std::string> solvers = {"step", "quick"};
  int lcnn_epochs = 5000;
  bool json = false;
};

struct LcnnFigures {
  double forward_ns = 0.0;
  double train_s = 0.0;
  std::size_t rows = 0;
  int epochs = 0;
};

// Leg-1 Hip-1's inputs and PID torques over a 20 s default walk: the study's first LCNN joint.
Dataset WalkData() {
  Scenario scenario;
  Simulation sim(scenario);
  const int joint = JointIndex(1, JointKind::kHip1);
  std::vector<std::array<double, kLcnnMaxInputs>> x;
  std::vector<double> y;
  while (sim.time_s() < 20.0) {
    x.push_back(LcnnInputs(LegInput(sim.sensors(), 1, scenario.physics.dt_s)));
    if (!sim.Step()) break;
    y.push_back(sim.sensors().applied_torque[joint]);
  }
  Dataset d;
  d.x.resize(static_cast<Eigen::Index>(y.size()), 6);
  d.y.resize(static_cast<Eigen::Index>(y.size()));
  for (std::size_t i = 0; i < y.size(); ++i) {
    for (int k = 0; k < 6; ++k) d.x(static_cast<Eigen::Index>(i), k) = x[i][k];
    d.y[static_cast<Eigen::Index>(i)] = y[i];
  }
  return d;
}

// The forward pass a controller makes every step (16 clusters, 6 inputs), and one training run
// of `epochs` on 3,200 rows (the study's 80 % of a 20 s walk) on this core.
LcnnFigures MeasureLcnn(int epochs) {
  const DatasetSplit split = SplitDataset(WalkData(), 0.2, 1);
  TrainConfig config;
  config.epochs = epochs;
  LcnnFigures f;
  f.rows = split.train.rows();
  f.epochs = epochs;
  ProgressBar bar("bench lcnn", epochs, "epochs");
  const auto t0 = std::chrono::steady_clock::now();
  const TrainResult r =
      TrainLcnn(split.train, split.test, config,
                [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); });
  f.train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bar.Finish();

  const Eigen::MatrixXd& x = split.test.x;
  std::vector<double> row(6);
  double sink = 0.0;
  constexpr int kCalls = 200000;
  const auto t1 = std::chrono::steady_clock::now();
  for (int i = 0; i < kCalls; ++i) {
    const Eigen::Index k = i % x.rows();
    for (int c = 0; c < 6; ++c) row[c] = x(k, c);
    sink += r.model.Predict(row.data());
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  f.forward_ns = 1e9 * wall / kCalls;
  if (!std::isfinite(sink)) std::fprintf(stderr, "hexapod bench: the LCNN output was not finite\n");
  return f;
}

struct SolverFigures {
  double physics_us = 0.0;
  double full_us = 0.0;
  double realtime_factor = 0.0;
  std::int64_t steps = 0;
  std::optional<Divergence> divergence;  // figures then cover only the steps before it
};

// Walks for `seconds` with everything a CLI run does: controllers, gait, sensors, metrics and
// the CSV recorder writing every step to /dev/null.
SolverFigures MeasureSolver(Solver solver, double seconds) {
  Scenario scenario;
  scenario.physics.solver = solver;
  Simulation sim(scenario);
  std::ofstream sink("/dev/null");
  CsvRecorder recorder(sink, 1);
  ProgressBar progress(std::string("bench ") + std::string(SolverName(solver)), seconds, "s");
  // Exactly what `hexapod simulate --csv` runs, metrics computed at the end included.
  const auto t0 = std::chrono::steady_clock::now();
  RunWalk(sim, seconds, [&](const Simulation& s) {
    recorder.Record(s);
    progress.Update(s.time_s());
  });
  recorder.Flush();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  progress.Finish();
  SolverFigures f;
  f.steps = sim.steps();
  f.divergence = sim.divergence();
  f.physics_us = 1e6 * sim.physics_wall_s() / static_cast<double>(f.steps);
  f.full_us = 1e6 * wall / static_cast<double>(f.steps);
  f.realtime_factor = scenario.physics.dt_s * 1e6 / f.full_us;
  return f;
}

int RunBench(const BenchOptions& o) {
  nlohmann::json doc = RunRecord("bench");
  doc["seconds"] = o.seconds;
  doc["hardware_threads"] = std::thread::hardware_concurrency();
  for (const auto& name : o.solvers) {
    const SolverFigures f =
        MeasureSolver(name == "quick" ? Solver::kQuick : Solver::kStep, o.seconds);
    doc["solvers"][name] = {{"physics_us", f.physics_us},
                            {"full_us", f.full_us},
                            {"pipeline_overhead_pct", 100.0 * (f.full_us / f.physics_us - 1.0)},
                            {"realtime_factor", f.realtime_factor},
                            {"steps", f.steps}};
    if (f.divergence) {
      doc["solvers"][name]["diverged_at_s"] = f.divergence->t_s;
      std::fprintf(stderr, "hexapod bench: the %s walk diverged at %.3f s (%s)\n", name.c_str(),
                   f.divergence->t_s, f.divergence->reason.c_str());
    }
  }
  if (o.lcnn_epochs > 0) {
    const LcnnFigures f = MeasureLcnn(o.lcnn_epochs);
    doc["lcnn"] = {
        {"forward_ns", f.forward_ns}, {"clusters", 16},           {"inputs", 6},
        {"train_s", f.train_s},       {"train_epochs", f.epochs}, {"train_rows", f.rows}};
  }
  if (o.json) {
    std::cout << doc.dump(2) << '\n';
    return kExitOk;
  }
  std::printf("%-8s %12s %12s %10s %10s\n", "solver", "physics_us", "full_us", "overhead",
              "x realtime");
  for (const auto& [name, f] : doc["solvers"].items()) {
    std::printf("%-8s %12.2f %12.2f %9.1f%% %10.1f\n", name.c_str(), f["physics_us"].get<double>(),
                f["full_us"].get<double>(), f["pipeline_overhead_pct"].get<double>(),
                f["realtime_factor"].get<double>());
  }
  if (doc.contains("lcnn")) {
    const auto& l = doc["lcnn"];
    std::printf(
        "lcnn: forward %.0f ns (16 clusters, 6 inputs); training %d epochs on %zu rows: %.1f s\n",
        l["forward_ns"].get<double>(), l["train_epochs"].get<int>(),
        l["train_rows"].get<std::size_t>(), l["train_s"].get<double>());
  }
  return kExitOk;
}

}  // namespace

Command AddBenchCommand(CLI::App& root) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* app = root.add_subcommand("bench", "Measure simulation cost per step");
  app->add_option("--seconds", o->seconds, "Simulated seconds per solver")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 600.0));
  app->add_option("--solver", o->solvers, "Solvers to measure")
      ->capture_default_str()
      ->check(CLI::IsMember({"step", "quick"}));
  app->add_option("--lcnn-epochs", o->lcnn_epochs, "Epochs of the LCNN training figure (0: skip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app->add_flag("--json", o->json, "Print the figures as JSON");
  return {app, [o] { return RunBench(*o); }};
}

}  // namespace hexapod::cli
