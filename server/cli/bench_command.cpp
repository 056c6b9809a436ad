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
#include "server/cli/render_bench.hpp"
#include "server/cli/run_record.hpp"
#include "server/cli/server_bench.hpp"
#include "sim/control/lcnn_controller.hpp"
#include "sim/engine/recorder.hpp"
#include "sim/experiments/evaluator.hpp"
#include "sim/experiments/robot_evolution.hpp"
#include "sim/learn/trainer.hpp"

namespace hexapod::cli {
namespace {

struct BenchOptions {
  double seconds = 20.0;
  std::vector<std::string> solvers = {"step", "quick"};
  int lcnn_epochs = 5000;
  int render_frames = 200;
  bool json = false;
  int server_sessions = 20;
  double server_hz = 50.0;
  double server_seconds = 10.0;
  int frame_sessions = 10;
  double frame_fps = 15.0;
  int evolve_walks = 16;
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

struct EvolveFigures {
  double walks_per_s = 0.0;  // 20 s-walk equivalents: simulated seconds / 20 per wall second
  double wall_s = 0.0;
};

// Robot evolution's own batch item (RobotTrialItem: one candidate = one 20 s walk with all 18
// joints on LCNNs) on `walks` random-network robots, as a first generation, on `workers` threads.
EvolveFigures MeasureEvolve(int walks, int workers) {
  RobotEvolutionSpec spec;
  spec.task = EvolutionTask::kWalk;
  const ItemFn item = RobotTrialItem(spec);
  std::vector<ItemData> inputs;
  for (int k = 0; k < walks; ++k) {
    ItemData weights;
    for (int j = 0; j < kJointCount; ++j) {
      const Eigen::MatrixXd& p =
          RandomLcnnModel(spec.random_shape, j, static_cast<std::uint64_t>(100 * k + j + 1))
              .net.params();
      weights.insert(weights.end(), p.data(), p.data() + p.size());  // column-major, as asked
    }
    inputs.push_back(std::move(weights));
  }
  ProgressBar bar("bench evolve x" + std::to_string(workers), walks, "walks");
  std::vector<ItemData> results;
  ThreadEvaluator evaluator(workers);
  const auto t0 = std::chrono::steady_clock::now();
  evaluator.Evaluate(
      inputs.size(), inputs, item, results,
      [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); }, nullptr);
  EvolveFigures f;
  f.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  bar.Finish();
  // A robot that diverges stops early: count what was simulated, not the robots.
  double simulated_s = 0.0;
  for (const ItemData& r : results) simulated_s += DecodeTrial(r).seconds_run;
  f.walks_per_s = simulated_s / spec.Seconds() / f.wall_s;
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
  if (o.evolve_walks > 0) {
    // Best of three alternating rounds: this VM's speed drifts by tens of percent over a
    // minute, which one round of each would read as a speed-up or a slow-down.
    EvolveFigures one, two;
    for (int round = 0; round < 3; ++round) {
      const EvolveFigures a = MeasureEvolve(o.evolve_walks, 1);
      const EvolveFigures b = MeasureEvolve(o.evolve_walks, 2);
      if (a.walks_per_s > one.walks_per_s) one = a;
      if (b.walks_per_s > two.walks_per_s) two = b;
    }
    doc["evolve"] = {{"walks", o.evolve_walks},
                     {"walk_seconds", 20.0},
                     {"joints_on_lcnn", kJointCount},
                     {"rounds", 3},
                     {"walks_per_s_1_worker", one.walks_per_s},
                     {"walks_per_s_2_workers", two.walks_per_s},
                     {"speedup_2_workers", two.walks_per_s / one.walks_per_s}};
  }
  // Before the server benchmark starts threads: it sets LP_NUM_THREADS.
  if (o.render_frames > 0) doc["render"] = RunRenderBench(o.render_frames);
  if (o.server_sessions > 0) {
    std::fprintf(stderr, "server: %d sessions in real time, each streamed at %g Hz for %g s ...\n",
                 o.server_sessions, o.server_hz, o.server_seconds);
    doc["server"] = RunServerBench({o.server_sessions, o.server_hz, o.server_seconds});
    if (o.frame_sessions > 0) {
      std::fprintf(stderr, "server: %d sessions with 50 Hz telemetry and %g fps frames ...\n",
                   o.frame_sessions, o.frame_fps);
      ServerBenchOptions f{o.frame_sessions, 50.0, o.server_seconds};
      f.frames_fps = o.frame_fps;
      f.health = false;
      doc["server"]["frames_run"] = RunServerBench(f);
    }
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
  if (doc.contains("evolve")) {
    const auto& e = doc["evolve"];
    std::printf(
        "evolve: %.2f walks/s on 1 worker, %.2f on 2 (x%.2f); 20 s walks, 18 joints on LCNNs\n",
        e["walks_per_s_1_worker"].get<double>(), e["walks_per_s_2_workers"].get<double>(),
        e["speedup_2_workers"].get<double>());
  }
  if (doc.contains("render")) {
    const auto& r = doc["render"];
    std::printf(
        "render: %s, JPEG q%d: render %.2f ms (p95 %.2f) + encode %.2f ms (p95 %.2f) per frame, "
        "%.1f KB; first frame %.1f ms\n",
        r["size"].get<std::string>().c_str(), r["quality"].get<int>(),
        r["render_ms"]["mean"].get<double>(), r["render_ms"]["p95"].get<double>(),
        r["encode_ms"]["mean"].get<double>(), r["encode_ms"]["p95"].get<double>(),
        r["jpeg_bytes"]["mean"].get<double>() / 1024.0, r["first_frame_ms"].get<double>());
  }
  if (doc.contains("server")) {
    const auto& s = doc["server"];
    std::printf(
        "server: %d sessions x %g Hz telemetry: sim clock %.3f-%.3f x wall, telemetry >= %.1f Hz, "
        "latency p50 %.2f ms p95 %.2f ms max %.2f ms, %.2f MB per session after the run\n",
        s["sessions"].get<int>(), s["telemetry_hz_requested"].get<double>(),
        s["sim_clock_ratio_min"].get<double>(), s["sim_clock_ratio_max"].get<double>(),
        s["telemetry_hz_min"].get<double>(), s["latency_ms_p50"].get<double>(),
        s["latency_ms_p95"].get<double>(), s["latency_ms_max"].get<double>(),
        s["rss_per_session_after_run_mb"].get<double>());
    if (s.contains("frames_run")) {
      const auto& f = s["frames_run"];
      std::printf(
          "server: %d sessions x (50 Hz telemetry + %g fps %s frames): frames >= %.1f fps per "
          "client, sim clock %.3f-%.3f x wall\n",
          f["sessions"].get<int>(), f["frames_fps_requested"].get<double>(),
          f["frame_size"].get<std::string>().c_str(), f["frames_per_s_min"].get<double>(),
          f["sim_clock_ratio_min"].get<double>(), f["sim_clock_ratio_max"].get<double>());
    }
    if (s["health"].contains("requests_per_s")) {
      std::printf("server: GET /api/health %.0f requests/s (%s)\n",
                  s["health"]["requests_per_s"].get<double>(),
                  s["health"]["tool"].get<std::string>().c_str());
    }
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
  app->add_option("--render-frames", o->render_frames,
                  "Frames of the render figure, 640x480 (0: skip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  app->add_option("--evolve-walks", o->evolve_walks,
                  "Robots (20 s walks) per worker count of the evolution figure (0: skip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 10000));
  app->add_flag("--json", o->json, "Print the figures as JSON");
  app->add_option("--server-sessions", o->server_sessions,
                  "Server benchmark: live sessions streamed at once (0: skip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 500));
  app->add_option("--server-hz", o->server_hz, "Server benchmark: telemetry rate per client")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 200.0));
  app->add_option("--frame-sessions", o->frame_sessions,
                  "Server benchmark: sessions also streaming 640x480 frames (0: skip that run)")
      ->capture_default_str()
      ->check(CLI::Range(0, 100));
  app->add_option("--frame-fps", o->frame_fps, "Server benchmark: frames per second per client")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 60.0));
  app->add_option("--server-seconds", o->server_seconds, "Server benchmark: measured seconds")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3600.0));
  return {app, [o] { return RunBench(*o); }};
}

}  // namespace hexapod::cli
