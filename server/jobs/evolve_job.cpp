// The evolve kind: the Rastrigin branch ("problem") and robot evolution ("task"), and the cores
// `hexapod evolve` shares with them.

#include "server/jobs/evolve_job.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>
#include <set>

#include "api/evolution_codec.hpp"
#include "api/lcnn_codec.hpp"
#include "server/cli/ranges.hpp"
#include "server/cli/run_record.hpp"
#include "server/jobs/kinds.hpp"
#include "server/jobs/remote.hpp"
#include "server/plot/plot.hpp"

namespace hexapod::jobs {

using nlohmann::json;

json RastriginStudyDocument(const FunctionStudySpec& spec, const FunctionStudy& study) {
  json doc = {{"run", cli::RunRecord("evolve", {{"problem", "rastrigin"},
                                                {"dims", spec.dims},
                                                {"A", spec.a},
                                                {"optimizer", spec.optimizer},
                                                {"generations", spec.generations},
                                                {"seeds", spec.seeds},
                                                {"max_evaluations", spec.max_evaluations},
                                                {"rotation_seed", spec.rotation_seed}})},
              {"summary",
               {{"median", study.median},
                {"q1", study.q1},
                {"q3", study.q3},
                {"fraction_below", study.success_fraction},
                {"threshold", spec.success_below}}},
              {"runs", json::array()}};
  for (const auto& r : study.runs) {
    std::vector<double> x(r.best_x.data(), r.best_x.data() + r.best_x.size());
    doc["runs"].push_back(
        {{"seed", r.seed},
         {"best", r.best},
         {"location", x},
         {"evaluations", r.evaluations},
         {"evaluations_to_success",
          r.evaluations_to_success ? json(*r.evaluations_to_success) : json(nullptr)}});
  }
  return doc;
}

std::string RastriginCurvesCsv(const FunctionStudy& study) {
  std::string s = "seed,generation,best\n";
  char buf[32];
  for (const auto& r : study.runs) {
    for (std::size_t g = 0; g < r.best_per_generation.size(); ++g) {
      s += std::to_string(r.seed) + ',' + std::to_string(g + 1) + ',';
      s.append(buf, std::to_chars(buf, buf + sizeof buf, r.best_per_generation[g]).ptr);
      s += '\n';
    }
  }
  return s;
}

void DrawRastriginStudy(const std::string& path, const FunctionStudySpec& spec,
                        const FunctionStudy& study) {
  plot::Panel panel{
      "best value so far, one line per seed", "generation", "f (log scale)", {}, true};
  for (const auto& r : study.runs) {
    plot::Series s{"seed " + std::to_string(r.seed), {}, {}};
    for (std::size_t g = 0; g < r.best_per_generation.size(); ++g) {
      s.x.push_back(static_cast<double>(g + 1));
      s.y.push_back(std::max(r.best_per_generation[g], 1e-12));  // log axis: floor at 1e-12
    }
    panel.series.push_back(std::move(s));
  }
  char title[160];
  std::snprintf(title, sizeof title,
                "%s on Rastrigin (n = %d, A = %g): median %.3g, %.0f %% below %g",
                spec.optimizer.c_str(), spec.dims, spec.a, study.median,
                100.0 * study.success_fraction, spec.success_below);
  plot::WriteLinePlots(path, title, {panel}, 1000, 600);
}

double DefaultEvolutionTarget(EvolutionTask task) {
  return task == EvolutionTask::kStand ? 0.9 : 0.5;
}

RobotEvolutionSpec MakeRobotEvolutionSpec(const RobotEvolveSettings& settings) {
  RobotEvolutionSpec spec;
  spec.task = settings.task;
  spec.optimizer = settings.optimizer;
  spec.joints = settings.joints;
  spec.generations = settings.generations;
  spec.seconds = settings.seconds;
  spec.seed = settings.seed;
  spec.ga.crossover = ParseCrossover(settings.crossover);
  spec.population = settings.population;
  spec.init_spread = settings.init_spread;
  spec.checkpoint_every = settings.checkpoint_every;
  spec.stop_at_target = settings.stop_at_target;
  spec.target = settings.target.value_or(DefaultEvolutionTarget(settings.task));
  spec.walk_fitness = ParseWalkFitness(settings.walk_fitness);
  spec.Validate();
  return spec;
}

void CheckResumeGenerations(int generations, int done, const std::string& name) {
  if (generations < done) {
    throw std::invalid_argument(name + " " + std::to_string(generations) +
                                ": the checkpoint already has " + std::to_string(done));
  }
}

void DrawRobotEvolution(const std::string& path, const RobotEvolutionSpec& spec,
                        const RobotEvolutionResult& r) {
  plot::Series best{"best so far", {}, {}}, mean{"mean of the round", {}, {}};
  std::vector<plot::Series> joints;
  for (int j : r.joints) joints.push_back({JointName(j), {}, {}});
  for (const auto& h : r.history) {
    best.x.push_back(h.generation);
    best.y.push_back(h.best);
    mean.x.push_back(h.generation);
    mean.y.push_back(h.mean);
    for (std::size_t i = 0; i < joints.size() && i < h.joint_fitness.size(); ++i) {
      joints[i].x.push_back(h.generation);
      joints[i].y.push_back(h.joint_fitness[i]);
    }
  }
  const bool stand = spec.task == EvolutionTask::kStand;
  char title[200];
  std::snprintf(title, sizeof title, "%s evolution, %s, seed %llu: best %.4g%s",
                std::string(EvolutionTaskName(spec.task)).c_str(), spec.optimizer.c_str(),
                static_cast<unsigned long long>(spec.seed), r.best_score.global,
                r.reached ? " (target reached)" : "");
  plot::WriteLinePlots(
      path, title,
      {{"global fitness",
        "generation",
        stand                                        ? "mean joint fitness"
        : spec.walk_fitness == WalkFitness::kUpright ? "upright distance x share (m)"
                                                     : "distance (m)",
        {best, mean}},
       {"per-joint fitness of the best robot", "generation", "fitness", joints}},
      1000, 360);
}

namespace {

FunctionStudySpec RastriginSpecFromJson(const json& spec) {
  FunctionStudySpec s;
  s.dims = spec.at("dims").get<int>();
  s.a = spec.at("a").get<double>();
  s.optimizer = spec.at("optimizer").get<std::string>();
  s.generations = spec.at("generations").get<int>();
  const json& seeds = spec.at("seeds");
  if (seeds.is_array()) {
    s.seeds = seeds.get<std::vector<std::uint64_t>>();
  } else {
    const auto first = seeds.at("first").get<std::uint64_t>();
    const auto last = seeds.at("last").get<std::uint64_t>();
    s.seeds = InputCheck("seeds", [&] { return cli::SeedRange(first, last); });
  }
  s.max_evaluations = spec.at("max_evaluations").get<std::int64_t>();
  s.rotation_seed = spec.at("rotation_seed").get<std::uint64_t>();
  InputCheck("", [&] { s.Validate(); });
  return s;
}

json RunRastrigin(const json& spec, JobRun& run) {
  const FunctionStudySpec s = RastriginSpecFromJson(spec);
  const FunctionStudy study =
      RunRastriginStudy(s, run.workers(), CountProgress(run, "seeds"), run.ctx().cancel);
  if (study.cancelled) throw JobCancelled();
  run.WriteArtifact("evolve.csv", "text/csv", "data", RastriginCurvesCsv(study));
  if (spec.at("picture").get<bool>()) {
    run.DrawPicture("evolve.png",
                    [&](const std::string& path) { DrawRastriginStudy(path, s, study); });
  }
  return RastriginStudyDocument(s, study);
}

// --- the task branch -----------------------------------------------------------------------------

namespace fs = std::filesystem;

bool IsTask(const json& spec) { return spec.contains("task"); }

// The evolved joints of a "joints" value: one selector or a list, their union, ascending.
std::vector<int> EvolvedJoints(const json& value) {
  const json list = value.is_array() ? value : json::array({value});
  std::set<int> joints;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto selector = list[i].get<std::string>();
    const std::string field = value.is_array() ? "joints/" + std::to_string(i) : "joints";
    for (int j : InputCheck(field, [&] { return SelectJoints(selector); })) joints.insert(j);
  }
  return {joints.begin(), joints.end()};
}

// The spec a task job runs; its starting networks loaded (`load_models`) through `resolve`, each
// for the joint its model names. Throws JobInputError naming the field.
RobotEvolutionSpec TaskSpecFromJson(const json& spec, const Resolver& resolve, bool load_models) {
  RobotEvolveSettings s;
  s.task =
      InputCheck("task", [&] { return ParseEvolutionTask(spec.at("task").get<std::string>()); });
  if (spec.at("controller").get<std::string>() != "lcnn") {
    throw JobInputError("controller: only lcnn controllers evolve");
  }
  s.joints = EvolvedJoints(spec.at("joints"));
  s.optimizer = spec.at("optimizer").get<std::string>();
  s.generations = spec.at("generations").get<int>();
  s.seconds = spec.at("seconds").get<double>();
  s.seed = spec.at("seed").get<std::uint64_t>();
  s.crossover = spec.at("crossover").get<std::string>();
  s.population = spec.at("population").get<int>();
  s.init_spread = spec.at("init_spread").get<double>();
  s.checkpoint_every = spec.at("checkpoint_every").get<int>();
  s.stop_at_target = spec.at("stop_at_target").get<bool>();
  if (!spec.at("target").is_null()) s.target = spec.at("target").get<double>();
  s.walk_fitness = spec.at("walk_fitness").get<std::string>();
  RobotEvolutionSpec evo = InputCheck("", [&] { return MakeRobotEvolutionSpec(s); });
  if (!load_models) return evo;

  const std::vector<int> evolved = evo.Joints();
  const json& init = spec.at("init");
  for (std::size_t i = 0; i < init.size(); ++i) {
    const std::string field = "init/" + std::to_string(i);
    const fs::path path = ResolveReference(resolve, init[i].get<std::string>(), "model", field);
    LcnnModel model = InputCheck(field, [&] { return api::LoadLcnnModel(path.string()); });
    const std::optional<int> joint = ParseJointName(model.joint);
    if (!joint) throw JobInputError(field + ": the model names no joint ('" + model.joint + "')");
    if (std::find(evolved.begin(), evolved.end(), *joint) == evolved.end()) {
      throw JobInputError(field + ": a model for " + model.joint +
                          ", which is not an evolved joint (see joints)");
    }
    evo.init[*joint].push_back(std::move(model));
  }
  InputCheck("", [&] { evo.Validate(); });  // the starts' shapes ("init: ...")
  return evo;
}

// A resumed job must continue its own run: the checkpoint's spec is the job's, but for the
// generations (a longer run may continue a shorter one).
void CheckSameRun(const RobotEvolutionSpec& job, const RobotEvolutionSpec& saved,
                  const fs::path& checkpoint) {
  json a = api::ToJson(job), b = api::ToJson(saved);
  a.erase("generations");
  b.erase("generations");
  if (a == b) return;
  std::string field = "spec";
  for (const auto& [key, value] : a.items()) {
    if (!b.contains(key) || b[key] != value) {
      field = key;
      break;
    }
  }
  throw JobInputError(field + ": differs from the run in " + checkpoint.string() +
                      "; resume it with its own spec, or use another output directory");
}

json RunTask(const json& spec, JobRun& run) {
  const JobContext& ctx = run.ctx();
  const RobotEvolutionSpec evo = TaskSpecFromJson(spec, ctx.resolve, true);
  const fs::path checkpoint = ctx.out_dir / "checkpoint.json";
  std::error_code ec;
  const bool has_checkpoint = fs::is_regular_file(checkpoint, ec);
  if (has_checkpoint && !ctx.resume) {
    // As `hexapod evolve --out`: a run is never overwritten by accident.
    throw JobInputError(
        "the output directory holds a run (checkpoint.json): resume it (hexapod run --resume) "
        "or use another directory");
  }
  // A job restarted before its first checkpoint simply starts again.
  const bool resume = has_checkpoint && ctx.resume;
  int resumed_at = -1;
  if (resume) {
    api::EvolutionCheckpointFile saved;
    try {
      saved = api::LoadEvolutionCheckpoint(checkpoint);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("cannot resume: ") + e.what());
    }
    CheckSameRun(evo, saved.spec, checkpoint);
    InputCheck("", [&] {
      CheckResumeGenerations(evo.generations, saved.checkpoint.generation, "generations");
    });
    resumed_at = saved.checkpoint.generation;
  }

  api::EvolutionDirectoryOptions options;
  options.workers = run.workers();
  options.cancel = ctx.cancel;
  options.resume = resume;
  options.created_by = cli::BuildIdentity();
  options.evaluator = [&](const RobotEvolutionSpec& running) {  // on MPI ranks, if any
    return MakeEvaluator(ctx.remote, run.workers(), kRobotTrialItems,
                         [&] { return RobotTrialContext(running); });
  };
  options.progress = [&](const EvolutionProgress& p) {
    char message[120];
    std::snprintf(message, sizeof message, "generation %d/%d, best %.4g", p.generation,
                  p.generations, p.best);
    std::string text = message;
    // Says that a restarted job continued its run rather than starting over.
    if (resumed_at >= 0) text += " (resumed at generation " + std::to_string(resumed_at) + ")";
    run.Progress(static_cast<double>(p.generation) / static_cast<double>(p.generations), text);
  };
  const api::EvolutionDirectoryRun done = api::RunEvolutionInDirectory(evo, ctx.out_dir, options);
  if (done.result.cancelled) throw JobCancelled();  // the checkpoint is written

  // The models go next to the other artifacts under their joint's name (leg1.hip1.json, as a
  // train job's): artifact names are plain file names.
  json models = json::object();
  for (const fs::path& path : done.outputs) {
    if (path.parent_path().filename() != "models") continue;
    const std::string name = path.filename().string();
    fs::rename(path, ctx.out_dir / name);
    run.AddArtifact(name, "application/json", "model");
    models[path.stem().string()] = name;
  }
  fs::remove(ctx.out_dir / "models", ec);  // empty now
  run.AddArtifact("history.csv", "text/csv", "data");
  run.AddArtifact("summary.json", "application/json", "data");
  run.AddArtifact("checkpoint.json", "application/json", "checkpoint");
  if (spec.at("picture").get<bool>()) {
    run.DrawPicture("history.png", [&](const std::string& path) {
      DrawRobotEvolution(path, done.spec, done.result);
    });
  }

  // The result is summary.json but for its wall time, which includes earlier sessions of a
  // resumed run: the job's wall time is in "timing".
  json result = json::parse(ReadFile(ctx.out_dir / "summary.json"));
  result.erase("wall_s");
  result["models"] = models;
  return result;
}

}  // namespace

json NormalizeEvolveJob(const json& spec) {
  return WithDefaults(spec, "job_evolve",
                      IsTask(spec) ? "/definitions/task" : "/definitions/rastrigin");
}

void CheckEvolveJob(const json& spec, const Resolver& resolve) {
  if (IsTask(spec)) {
    TaskSpecFromJson(spec, resolve, static_cast<bool>(resolve));
  } else {
    RastriginSpecFromJson(spec);
  }
}

json RunEvolveJob(const json& spec, JobRun& run) {
  return IsTask(spec) ? RunTask(spec, run) : RunRastrigin(spec, run);
}

}  // namespace hexapod::jobs
