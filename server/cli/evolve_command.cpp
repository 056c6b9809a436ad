// `hexapod evolve`: optimisers on a known function (SPEC §7.3, `--problem rastrigin`) and
// evolving the robot's LCNN joint controllers (SPEC §7.1–7.2, `--task stand|walk`).

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "api/evolution_codec.hpp"
#include "api/lcnn_codec.hpp"
#include "server/cli/command.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/ranges.hpp"
#include "server/cli/run_record.hpp"
#include "server/jobs/evolve_job.hpp"
#include "server/jobs/remote.hpp"

namespace hexapod::cli {
namespace {

struct EvolveOptions {
  std::string problem;
  std::string task;
  std::string controller = "lcnn";
  std::string joints = "all";
  double seconds = 0.0;
  std::uint64_t seed = 1;
  std::vector<std::string> init;
  std::string out;
  std::string resume;
  double target = -1.0;  // < 0: the task's default
  std::string walk_fitness = "distance";
  std::string crossover = "blend";
  int population = 0;
  double init_spread = 0.5;
  int checkpoint_every = 25;
  bool no_stop = false;
  int dims = 2;
  double a = 2.0;
  std::string optimizer = "study-ga";
  int generations = 3000;
  std::string seeds = "1-20";
  std::int64_t max_evaluations = 0;
  std::uint64_t rotation_seed = 0;
  int workers = 0;
  std::string json;
  std::string picture;
};

// --- robot evolution ---------------------------------------------------------------------------

// Ctrl-C sets this; the evolution stops at its next check and writes a checkpoint. A lock-free
// atomic is safe to store to from a signal handler.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void OnInterrupt(int) { g_interrupted.store(true); }

// Restores the default SIGINT action when the command ends (a second Ctrl-C then kills).
class InterruptGuard {
 public:
  InterruptGuard() {
    g_interrupted = false;
    previous_ = std::signal(SIGINT, OnInterrupt);
  }
  ~InterruptGuard() { std::signal(SIGINT, previous_ == SIG_ERR ? SIG_DFL : previous_); }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;

 private:
  void (*previous_)(int);
};

// "all", "leg1.*", "leg1.hip1" or a comma-separated list of those: ascending, no repeats.
std::vector<int> ParseJointList(const std::string& text) {
  std::set<int> joints;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    for (int j : ParseJointSelector(text.substr(start, comma - start))) joints.insert(j);
    start = comma + 1;
  }
  return {joints.begin(), joints.end()};
}

// DIR/legN.JOINT.json for every evolved joint (the layout `hexapod train --joint all` writes).
void LoadInit(RobotEvolutionSpec& spec, const std::vector<std::string>& dirs) {
  for (const std::string& dir : dirs) {
    if (!std::filesystem::is_directory(dir)) {
      throw std::invalid_argument("--init " + dir + ": not a directory of LCNN model files");
    }
    for (int j : spec.Joints()) {
      const std::filesystem::path path = std::filesystem::path(dir) / (JointName(j) + ".json");
      if (!std::filesystem::exists(path)) {
        throw std::invalid_argument("--init " + dir + ": no model for " + JointName(j) + " (" +
                                    path.string() + ")");
      }
      spec.init[j].push_back(api::LoadLcnnModel(path.string()));
    }
  }
}

int RunRobotEvolve(const EvolveOptions& o, bool generations_given) {
  RobotEvolutionSpec spec;
  std::string dir;
  try {
    if (!o.problem.empty()) throw std::invalid_argument("--problem and --task exclude each other");
    if (o.controller != "lcnn") {
      throw std::invalid_argument("--controller: only lcnn controllers evolve, got '" +
                                  o.controller + "'");
    }
    if (o.resume.empty() && o.out.empty()) {
      throw std::invalid_argument("--out DIR is required (or --resume DIR)");
    }
    if (!o.resume.empty() && !o.out.empty() && o.out != o.resume) {
      throw std::invalid_argument("--resume writes into its own directory; drop --out");
    }
    if (!o.resume.empty()) {
      // The run's spec comes from its checkpoint; only --generations may change.
      dir = o.resume;
      const auto saved =
          api::LoadEvolutionCheckpoint(std::filesystem::path(dir) / "checkpoint.json");
      spec = saved.spec;
      if (generations_given) spec.generations = o.generations;
      jobs::CheckResumeGenerations(spec.generations, saved.checkpoint.generation, "--generations");
    } else {
      dir = o.out;
      jobs::RobotEvolveSettings settings;
      settings.task = ParseEvolutionTask(o.task);
      settings.joints = ParseJointList(o.joints);
      settings.optimizer = o.optimizer;
      settings.generations = o.generations;
      settings.seconds = o.seconds;
      settings.seed = o.seed;
      settings.crossover = o.crossover;
      settings.population = o.population;
      settings.init_spread = o.init_spread;
      settings.checkpoint_every = o.checkpoint_every;
      settings.stop_at_target = !o.no_stop;
      if (o.target >= 0.0) settings.target = o.target;
      settings.walk_fitness = o.walk_fitness;
      spec = jobs::MakeRobotEvolutionSpec(settings);
      LoadInit(spec, o.init);
      spec.Validate();
      if (std::filesystem::exists(std::filesystem::path(dir) / "checkpoint.json")) {
        throw std::invalid_argument("--out " + dir +
                                    " already holds a run (checkpoint.json): use --resume " + dir +
                                    " or another directory");
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod evolve: %s\n", e.what());
    return kExitBadInput;
  }

  // Under mpirun/srun the candidates go to the worker ranks (docs/cluster.md).
  jobs::RemoteBackend* const remote = jobs::ActiveRemoteBackend();
  const bool on_mpi = remote != nullptr && remote->Workers() > 0;
  std::printf("evolving %zu joints (%s, %s, %d generations of %.3g s, seed %llu) into %s%s%s\n",
              spec.Joints().size(), std::string(EvolutionTaskName(spec.task)).c_str(),
              spec.optimizer.c_str(), spec.generations, spec.Seconds(),
              static_cast<unsigned long long>(spec.seed), dir.c_str(), on_mpi ? " on " : "",
              on_mpi ? remote->Describe().c_str() : "");
  std::fflush(stdout);
  const InterruptGuard guard;
  ProgressBar bar("evolve", spec.generations, "gens");
  const int log_every = std::max(1, spec.generations / 20);  // for logs when stderr is no TTY
  api::EvolutionDirectoryOptions options;
  options.workers = o.workers;
  options.cancel = &g_interrupted;
  options.resume = !o.resume.empty();
  options.created_by = BuildIdentity();
  options.evaluator = [&](const RobotEvolutionSpec& running) {
    return jobs::MakeEvaluator(remote, o.workers, jobs::kRobotTrialItems,
                               [&] { return jobs::RobotTrialContext(running); });
  };
  options.progress = [&](const EvolutionProgress& p) {
    char note[80];
    std::snprintf(note, sizeof note, "best %.4g", p.best);
    bar.Update(p.generation, note);
    if (!bar.enabled() && (p.generation % log_every == 0 || p.generation == p.generations)) {
      std::printf("generation %d/%d: best %.6g, mean %.6g, %lld evaluations\n", p.generation,
                  p.generations, p.best, p.mean, static_cast<long long>(p.evaluations));
      std::fflush(stdout);
    }
  };
  api::EvolutionDirectoryRun run;
  try {
    run = api::RunEvolutionInDirectory(spec, dir, options);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod evolve: %s\n", e.what());
    return kExitBadInput;
  }
  if (run.result.cancelled) {
    bar.Update(run.result.generations_done);
    // Under MPI a failed worker rank ends the run this way too: say which one.
    const std::string why = remote != nullptr && remote->Stopped()
                                ? remote->StopReason() + "; stopped"
                                : std::string("interrupted");
    std::fprintf(stderr,
                 "\nhexapod evolve: %s after %d generations; checkpoint in %s\n"
                 "  resume with: hexapod evolve --resume %s%s\n",
                 why.c_str(), run.result.generations_done, run.checkpoint.string().c_str(),
                 dir.c_str(), remote != nullptr ? " (under mpirun or on one machine)" : "");
    return kExitFailure;
  }
  bar.Finish();

  const RobotEvolutionResult& r = run.result;
  std::printf("%-10s %10s %14s\n", "joint", "fitness",
              spec.task == EvolutionTask::kStand ? "error (deg)" : "sub-fitness");
  for (std::size_t i = 0; i < r.joints.size(); ++i) {
    const int j = r.joints[i];
    std::printf("%-10s %10.4f %14.4g\n", JointName(j).c_str(), r.best_score.joints[i],
                spec.task == EvolutionTask::kStand ? r.best_trial.error_deg[j]
                                                   : r.best_trial.sub_fitness[j]);
  }
  std::printf(
      "best fitness %.6g after %d generations (%lld evaluations, %.1f s); distance %.3f m "
      "(PID %.3f m), %s; target %s\n",
      r.best_score.global, r.generations_done, static_cast<long long>(r.evaluations), run.wall_s,
      r.best_trial.distance_m, r.reference.pid.distance_m,
      r.best_trial.diverged ? "diverged" : (r.best_trial.fell ? "fell" : "no fall"),
      r.reached ? "reached" : "not reached");
  for (const auto& path : run.outputs) std::printf("wrote %s\n", path.string().c_str());
  const std::string picture = (std::filesystem::path(dir) / "history.png").string();
  return WriteOptionalPicture("evolve", picture,
                              [&] { jobs::DrawRobotEvolution(picture, spec, r); });
}

// --- Rastrigin -----------------------------------------------------------------------------------

int RunEvolve(const EvolveOptions& o) {
  FunctionStudySpec spec;
  std::unique_ptr<PendingFile> json;
  try {
    if (o.problem != "rastrigin") {
      throw std::invalid_argument("--problem: expected rastrigin (or --task stand|walk)");
    }
    if (jobs::ActiveRemoteBackend() != nullptr) {
      throw std::invalid_argument(
          "--problem rastrigin does not run under MPI (its seeds run on threads): start it "
          "without mpirun or srun; --task runs under MPI");
    }
    spec.dims = o.dims;
    spec.a = o.a;
    spec.optimizer = o.optimizer;
    spec.generations = o.generations;
    spec.seeds = ParseSeeds(o.seeds, "--seeds");
    spec.max_evaluations = o.max_evaluations;
    spec.rotation_seed = o.rotation_seed;
    spec.Validate();
    if (!o.json.empty()) json = std::make_unique<PendingFile>(o.json);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod evolve: %s\n", e.what());
    return kExitBadInput;
  }
  ProgressBar bar("evolve", static_cast<double>(spec.seeds.size()), "seeds");
  const FunctionStudy study = RunRastriginStudy(
      spec, o.workers,
      [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); });
  bar.Finish();

  const nlohmann::json doc = jobs::RastriginStudyDocument(spec, study);
  std::printf("%6s %14s %12s %14s  %s\n", "seed", "best f", "evaluations", "evals to 1e-3",
              "location");
  for (const auto& r : study.runs) {
    std::vector<double> x(r.best_x.data(), r.best_x.data() + r.best_x.size());
    std::printf("%6llu %14.6g %12lld %14s  (%s)\n", static_cast<unsigned long long>(r.seed), r.best,
                static_cast<long long>(r.evaluations),
                r.evaluations_to_success ? std::to_string(*r.evaluations_to_success).c_str() : "-",
                x.size() <= 4 ? [&] {
                  std::string s;
                  for (double v : x) s += (s.empty() ? "" : ", ") + std::to_string(v).substr(0, 8);
                  return s;
                }().c_str()
                              : "...");
  }
  std::printf("median %.4g (quartiles %.4g, %.4g); %.0f %% of seeds below %g\n", study.median,
              study.q1, study.q3, 100.0 * study.success_fraction, spec.success_below);
  if (json) {
    json->stream() << doc.dump(2) << '\n';
    json->Commit();
  }
  return WriteOptionalPicture("evolve", o.picture,
                              [&] { jobs::DrawRastriginStudy(o.picture, spec, study); });
}

}  // namespace

Command AddEvolveCommand(CLI::App& root) {
  auto o = std::make_shared<EvolveOptions>();
  CLI::App* app = root.add_subcommand(
      "evolve",
      "Optimisers (study GA, CMA-ES, differential evolution) on Rastrigin, or evolving the "
      "robot's LCNN joint controllers");
  app->add_option("--problem", o->problem, "Known test function: rastrigin");
  app->add_option("--task", o->task, "Evolve the robot's LCNN controllers: stand or walk")
      ->check(CLI::IsMember({"stand", "walk"}));
  app->add_option("--controller", o->controller, "Controller kind that evolves (lcnn)")
      ->capture_default_str();
  app->add_option("--joints", o->joints, "Joints on evolved LCNNs: all, legN.*, leg1.hip1")
      ->capture_default_str();
  app->add_option("--seconds", o->seconds, "Simulated seconds per evaluation (0: 5 stand, 20 walk)")
      ->capture_default_str();
  app->add_option("--seed", o->seed, "Seed of a robot evolution")->capture_default_str();
  app->add_option("--init", o->init,
                  "Directory of starting LCNN models (hexapod train --joint all); repeat for "
                  "several starts per joint (default: random weights)");
  app->add_option("--out", o->out, "Output directory of a robot evolution");
  app->add_option("--resume", o->resume, "Continue the interrupted run in this directory");
  app->add_option("--target", o->target,
                  "stand: per-joint fitness to reach (0.9); walk: fraction of the PID walk's "
                  "distance (0.5)");
  app->add_option("--walk-fitness", o->walk_fitness,
                  "walk: distance (in the run, halved after a fall) or upright (until the first "
                  "fall, times the share of the run before it)")
      ->capture_default_str()
      ->check(CLI::IsMember({"distance", "upright"}));
  app->add_option("--crossover", o->crossover, "study-ga: blend, mean, column, row or any")
      ->capture_default_str()
      ->check(CLI::IsMember({"blend", "mean", "column", "row", "any"}));
  app->add_option("--population", o->population, "cmaes/de population (0: default)")
      ->capture_default_str();
  app->add_option("--init-spread", o->init_spread,
                  "cmaes/de: half-width of the start box; study-ga: perturbation of a single start")
      ->capture_default_str();
  app->add_option("--checkpoint-every", o->checkpoint_every, "Generations between checkpoints")
      ->capture_default_str();
  app->add_flag("--no-stop", o->no_stop, "Run every generation even once the target is reached");
  app->add_option("--dims", o->dims, "Dimensions n")->capture_default_str();
  app->add_option("--A", o->a, "Rastrigin's A")->capture_default_str();
  app->add_option("--optimizer", o->optimizer, "study-ga, cmaes or de")
      ->capture_default_str()
      ->check(CLI::IsMember({"study-ga", "cmaes", "de"}));
  app->add_option("--generations", o->generations, "Generations per run")->capture_default_str();
  app->add_option("--seeds", o->seeds, "FIRST-LAST or a list")->capture_default_str();
  app->add_option("--max-evaluations", o->max_evaluations,
                  "Stop each run after the generation that reaches this many (0: no cap)")
      ->capture_default_str()
      ->check(CLI::NonNegativeNumber);
  app->add_option("--rotation-seed", o->rotation_seed,
                  "Rotate Rastrigin by a random rotation with this seed (0: not rotated)")
      ->capture_default_str();
  app->add_option("--workers", o->workers, "Threads (0: one per core)")->capture_default_str();
  app->add_option("--json", o->json, "Per-seed results and summary");
  app->add_option("--picture", o->picture, "PNG: best value per generation");
  return {app, [o, app] {
            return o->task.empty() && o->resume.empty()
                       ? RunEvolve(*o)
                       : RunRobotEvolve(*o, app->count("--generations") > 0);
          }};
}

}  // namespace hexapod::cli
