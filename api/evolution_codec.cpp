#include "api/evolution_codec.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include "api/lcnn_codec.hpp"

namespace hexapod::api {
namespace {

using nlohmann::json;

json Number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double NumberFrom(const json& j, const std::string& path) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const auto s = j.get<std::string>();
    if (s == "nan") return std::nan("");
    if (s == "inf") return INFINITY;
    if (s == "-inf") return -INFINITY;
  }
  throw CodecError(path + ": expected a number, got " + j.dump());
}

json Numbers(const double* v, std::size_t n) {
  json a = json::array();
  for (std::size_t i = 0; i < n; ++i) a.push_back(Number(v[i]));
  return a;
}
json Numbers(const std::vector<double>& v) { return Numbers(v.data(), v.size()); }
json Numbers(const Eigen::VectorXd& v) {
  return Numbers(v.data(), static_cast<std::size_t>(v.size()));
}

std::vector<double> NumbersFrom(const json& j, const std::string& path) {
  if (!j.is_array()) throw CodecError(path + ": expected an array of numbers");
  std::vector<double> v;
  v.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    v.push_back(NumberFrom(j[i], path + "[" + std::to_string(i) + "]"));
  }
  return v;
}

const json& Field(const json& j, const char* key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw CodecError(path + ": missing '" + key + "'");
  return j[key];
}

template <typename T>
T Get(const json& j, const char* key, const std::string& path) {
  const json& v = Field(j, key, path);
  try {
    return v.get<T>();
  } catch (const json::exception&) {
    throw CodecError(path + "." + key + ": wrong type (" + v.dump() + ")");
  }
}

std::string JointList(const std::vector<int>& joints) {
  std::string s;
  for (int j : joints) {
    if (!s.empty()) s += ',';
    s += JointName(j);
  }
  return s;
}

int JointFrom(const json& j, const std::string& path) {
  if (!j.is_string()) throw CodecError(path + ": expected a joint name");
  const auto joint = ParseJointName(j.get<std::string>());
  if (!joint) throw CodecError(path + ": unknown joint '" + j.get<std::string>() + "'");
  return *joint;
}

void WriteAtomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path partial = path.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    if (!out) throw CodecError("cannot write '" + partial.string() + "'");
    out << text;
    if (!out) throw CodecError("writing '" + partial.string() + "' failed");
  }
  std::filesystem::rename(partial, path);
}

json RecordJson(const GenerationRecord& r) {
  return {{"generation", r.generation},   {"best", Number(r.best)},
          {"mean", Number(r.mean)},       {"joint_fitness", Numbers(r.joint_fitness)},
          {"evaluations", r.evaluations}, {"best_distance_m", Number(r.best_distance_m)},
          {"best_fell", r.best_fell}};
}

GenerationRecord RecordFrom(const json& j, const std::string& path) {
  GenerationRecord r;
  r.generation = Get<int>(j, "generation", path);
  r.best = NumberFrom(Field(j, "best", path), path + ".best");
  r.mean = NumberFrom(Field(j, "mean", path), path + ".mean");
  r.joint_fitness = NumbersFrom(Field(j, "joint_fitness", path), path + ".joint_fitness");
  r.evaluations = Get<std::int64_t>(j, "evaluations", path);
  r.best_distance_m = NumberFrom(Field(j, "best_distance_m", path), path + ".best_distance_m");
  r.best_fell = Get<bool>(j, "best_fell", path);
  return r;
}

// Every joint's values in full, so a trial comes back exactly.
json TrialJson(const RobotTrial& t) {
  return {{"diverged", t.diverged},
          {"fell", t.fell},
          {"distance_m", Number(t.distance_m)},
          {"upright_distance_m", Number(t.upright_distance_m)},
          {"upright_s", Number(t.upright_s)},
          {"seconds_run", Number(t.seconds_run)},
          {"error_deg", Numbers(t.error_deg.data(), t.error_deg.size())},
          {"sub_fitness", Numbers(t.sub_fitness.data(), t.sub_fitness.size())}};
}

RobotTrial TrialFrom(const json& j, const std::string& path) {
  RobotTrial t;
  t.diverged = Get<bool>(j, "diverged", path);
  t.fell = Get<bool>(j, "fell", path);
  t.distance_m = NumberFrom(Field(j, "distance_m", path), path + ".distance_m");
  t.seconds_run = NumberFrom(Field(j, "seconds_run", path), path + ".seconds_run");
  // Older checkpoints lack these; their runs scored the whole distance.
  t.upright_distance_m =
      j.contains("upright_distance_m")
          ? NumberFrom(Field(j, "upright_distance_m", path), path + ".upright_distance_m")
          : t.distance_m;
  t.upright_s = j.contains("upright_s")
                    ? NumberFrom(Field(j, "upright_s", path), path + ".upright_s")
                    : t.seconds_run;
  const auto e = NumbersFrom(Field(j, "error_deg", path), path + ".error_deg");
  const auto s = NumbersFrom(Field(j, "sub_fitness", path), path + ".sub_fitness");
  if (e.size() != kJointCount || s.size() != kJointCount) {
    throw CodecError(path + ": error_deg and sub_fitness need 18 values");
  }
  std::copy(e.begin(), e.end(), t.error_deg.begin());
  std::copy(s.begin(), s.end(), t.sub_fitness.begin());
  return t;
}

std::string MutationName(MutationDraw m) {
  return m == MutationDraw::kSymmetric ? "symmetric" : "floored";
}

std::string CsvNumber(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

}  // namespace

json ToJson(const OptimizerState& state) {
  json values = json::object();
  for (const auto& [name, v] : state.values) values[name] = Numbers(v);
  return {{"kind", state.kind}, {"rng_engine", state.rng_engine}, {"values", values}};
}

OptimizerState OptimizerStateFromJson(const json& j) {
  const std::string path = "optimizer";
  OptimizerState state;
  state.kind = Get<std::string>(j, "kind", path);
  state.rng_engine = Get<std::string>(j, "rng_engine", path);
  const json& values = Field(j, "values", path);
  if (!values.is_object()) throw CodecError(path + ".values: expected an object");
  for (const auto& [name, v] : values.items()) {
    state.values[name] = NumbersFrom(v, path + ".values." + name);
  }
  return state;
}

json SpecSummaryJson(const RobotEvolutionSpec& spec) {
  json init = json::object();
  for (const auto& [joint, models] : spec.init) init[JointName(joint)] = models.size();
  const Scenario& sc = spec.scenario;
  return {{"task", EvolutionTaskName(spec.task)},
          {"optimizer", spec.optimizer},
          {"joints", JointList(spec.Joints())},
          {"generations", spec.generations},
          {"seconds", spec.Seconds()},
          {"seed", spec.seed},
          {"init_models", init},
          {"random_shape",
           {{"inputs", spec.random_shape.inputs},
            {"clusters", spec.random_shape.clusters},
            {"slope", spec.random_shape.slope}}},
          {"ga",
           {{"max_size", spec.ga.max_size},
            {"crossover", CrossoverName(spec.ga.crossover)},
            {"mutation", MutationName(spec.ga.mutation)},
            {"mutation_probability", spec.ga.mutation_probability},
            {"freeze_at", spec.ga.freeze_at ? json(*spec.ga.freeze_at) : json(nullptr)}}},
          {"init_spread", spec.init_spread},
          {"population", spec.population},
          {"target", spec.target},
          {"walk_fitness", WalkFitnessName(spec.walk_fitness)},
          {"stop_at_target", spec.stop_at_target},
          {"final_window_s", spec.final_window_s},
          {"checkpoint_every", spec.checkpoint_every},
          {"scenario",
           {{"preset", sc.preset},
            {"start", StartPoseName(sc.start)},
            {"stand_s", sc.stand_s},
            {"dt_s", sc.physics.dt_s},
            {"physics_seed", sc.physics.seed},
            {"gait", ToJson(sc.gait)},
            {"terrain", ToJson(sc.terrain)}}}};
}

json ToJson(const RobotEvolutionSpec& spec) {
  if (spec.score) throw CodecError("spec: a custom score function cannot be saved");
  json j = SpecSummaryJson(spec);
  j["seconds"] = spec.seconds;  // as given (0: the task's default)
  j["joints"] = json::array();
  for (int joint : spec.joints) j["joints"].push_back(JointName(joint));
  json init = json::object();
  for (const auto& [joint, models] : spec.init) {
    json list = json::array();
    for (const LcnnModel& m : models) list.push_back(ToJson(m));
    init[JointName(joint)] = list;
  }
  j.erase("init_models");
  j["init"] = init;
  return j;
}

RobotEvolutionSpec RobotEvolutionSpecFromJson(const json& j) {
  const std::string path = "spec";
  RobotEvolutionSpec spec;
  try {
    spec.task = ParseEvolutionTask(Get<std::string>(j, "task", path));
    spec.optimizer = Get<std::string>(j, "optimizer", path);
    const json& joints = Field(j, "joints", path);
    if (!joints.is_array()) throw CodecError(path + ".joints: expected an array of joint names");
    for (std::size_t i = 0; i < joints.size(); ++i) {
      spec.joints.push_back(JointFrom(joints[i], path + ".joints[" + std::to_string(i) + "]"));
    }
    spec.generations = Get<int>(j, "generations", path);
    spec.seconds = Get<double>(j, "seconds", path);
    spec.seed = Get<std::uint64_t>(j, "seed", path);
    const json& init = Field(j, "init", path);
    if (!init.is_object()) throw CodecError(path + ".init: expected an object");
    for (const auto& [name, list] : init.items()) {
      const int joint = JointFrom(name, path + ".init");
      if (!list.is_array()) throw CodecError(path + ".init." + name + ": expected an array");
      for (const json& m : list) spec.init[joint].push_back(LcnnModelFromJson(m));
    }
    const json& shape = Field(j, "random_shape", path);
    spec.random_shape.inputs = Get<int>(shape, "inputs", path + ".random_shape");
    spec.random_shape.clusters = Get<int>(shape, "clusters", path + ".random_shape");
    spec.random_shape.slope = Get<double>(shape, "slope", path + ".random_shape");
    const json& ga = Field(j, "ga", path);
    spec.ga.max_size = Get<int>(ga, "max_size", path + ".ga");
    spec.ga.crossover = ParseCrossover(Get<std::string>(ga, "crossover", path + ".ga"));
    const auto mutation = Get<std::string>(ga, "mutation", path + ".ga");
    if (mutation != "symmetric" && mutation != "floored") {
      throw CodecError(path + ".ga.mutation: expected symmetric or floored");
    }
    spec.ga.mutation = mutation == "symmetric" ? MutationDraw::kSymmetric : MutationDraw::kFloored;
    spec.ga.mutation_probability = Get<double>(ga, "mutation_probability", path + ".ga");
    const json& freeze = Field(ga, "freeze_at", path + ".ga");
    if (!freeze.is_null()) spec.ga.freeze_at = Get<double>(ga, "freeze_at", path + ".ga");
    spec.init_spread = Get<double>(j, "init_spread", path);
    spec.population = Get<int>(j, "population", path);
    spec.target = Get<double>(j, "target", path);
    // Absent from checkpoints written before it existed: those ran the distance fitness.
    if (j.contains("walk_fitness")) {
      spec.walk_fitness = ParseWalkFitness(Get<std::string>(j, "walk_fitness", path));
    }
    spec.stop_at_target = Get<bool>(j, "stop_at_target", path);
    spec.final_window_s = Get<double>(j, "final_window_s", path);
    spec.checkpoint_every = Get<int>(j, "checkpoint_every", path);
    const json& sc = Field(j, "scenario", path);
    const std::string sp = path + ".scenario";
    spec.scenario.preset = Get<std::string>(sc, "preset", sp);
    const auto start = Get<std::string>(sc, "start", sp);
    if (start != "stand" && start != "lying") throw CodecError(sp + ".start: stand or lying");
    spec.scenario.start = start == "stand" ? StartPose::kStand : StartPose::kLying;
    spec.scenario.stand_s = Get<double>(sc, "stand_s", sp);
    spec.scenario.physics.dt_s = Get<double>(sc, "dt_s", sp);
    spec.scenario.physics.seed = Get<std::uint32_t>(sc, "physics_seed", sp);
    spec.scenario.gait = GaitParamsFromJson(Field(sc, "gait", sp));
    spec.scenario.terrain = TerrainSpecFromJson(Field(sc, "terrain", sp), sp + ".terrain");
    spec.Validate();
  } catch (const CodecError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw CodecError(path + ": " + e.what());
  }
  return spec;
}

json ToJson(const RobotTrial& t, const std::vector<int>& joints) {
  json error = json::object(), sub = json::object();
  for (int j : joints) {
    error[JointName(j)] = Number(t.error_deg[j]);
    sub[JointName(j)] = Number(t.sub_fitness[j]);
  }
  return {{"diverged", t.diverged},     {"fell", t.fell},
          {"distance_m", t.distance_m}, {"upright_distance_m", t.upright_distance_m},
          {"upright_s", t.upright_s},   {"seconds_run", t.seconds_run},
          {"error_deg", error},         {"sub_fitness", sub}};
}

json ToJson(const GenerationRecord& record) { return RecordJson(record); }

void SaveEvolutionCheckpoint(const std::filesystem::path& path, const EvolutionCheckpointFile& f) {
  const RobotEvolutionCheckpoint& cp = f.checkpoint;
  json history = json::array();
  for (const auto& r : cp.history) history.push_back(RecordJson(r));
  const json doc = {
      {"format", kEvolutionCheckpointFormat},
      {"version", kEvolutionCheckpointVersion},
      {"wall_s", f.wall_s},
      {"spec", ToJson(f.spec)},
      {"generation", cp.generation},
      {"optimizer", ToJson(cp.optimizer)},
      {"history", history},
      {"best_genotype", Numbers(cp.best_genotype)},
      {"best_trial", TrialJson(cp.best_trial)},
      {"best_score",
       {{"global", Number(cp.best_score.global)}, {"joints", Numbers(cp.best_score.joints)}}}};
  WriteAtomically(path, doc.dump() + "\n");
}

EvolutionCheckpointFile LoadEvolutionCheckpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CodecError("cannot read checkpoint '" + path.string() + "'");
  std::stringstream text;
  text << in.rdbuf();
  try {
    const json doc = ParseJson(text.str(), path.string());
    const std::string p = "checkpoint";
    if (Get<std::string>(doc, "format", p) != kEvolutionCheckpointFormat) {
      throw CodecError(p + ".format: expected \"" + kEvolutionCheckpointFormat + "\"");
    }
    if (Get<int>(doc, "version", p) != kEvolutionCheckpointVersion) {
      throw CodecError(p + ".version: this build reads version " +
                       std::to_string(kEvolutionCheckpointVersion));
    }
    EvolutionCheckpointFile f;
    f.wall_s = Get<double>(doc, "wall_s", p);
    f.spec = RobotEvolutionSpecFromJson(Field(doc, "spec", p));
    RobotEvolutionCheckpoint& cp = f.checkpoint;
    cp.generation = Get<int>(doc, "generation", p);
    cp.optimizer = OptimizerStateFromJson(Field(doc, "optimizer", p));
    const json& history = Field(doc, "history", p);
    if (!history.is_array()) throw CodecError(p + ".history: expected an array");
    for (std::size_t i = 0; i < history.size(); ++i) {
      cp.history.push_back(RecordFrom(history[i], p + ".history[" + std::to_string(i) + "]"));
    }
    const auto best = NumbersFrom(Field(doc, "best_genotype", p), p + ".best_genotype");
    cp.best_genotype =
        Eigen::Map<const Eigen::VectorXd>(best.data(), static_cast<Eigen::Index>(best.size()));
    cp.best_trial = TrialFrom(Field(doc, "best_trial", p), p + ".best_trial");
    const json& score = Field(doc, "best_score", p);
    cp.best_score.global = NumberFrom(Field(score, "global", p), p + ".best_score.global");
    cp.best_score.joints = NumbersFrom(Field(score, "joints", p), p + ".best_score.joints");
    return f;
  } catch (const CodecError& e) {
    const std::string what = e.what();
    throw CodecError(what.rfind(path.string(), 0) == 0 ? what : path.string() + ": " + what);
  }
}

std::vector<std::filesystem::path> WriteEvolutionOutputs(const std::filesystem::path& dir,
                                                         const RobotEvolutionSpec& spec,
                                                         const RobotEvolutionResult& result,
                                                         double wall_s,
                                                         const std::string& created_by) {
  std::vector<std::filesystem::path> written;
  std::filesystem::create_directories(dir / "models");
  json joint_fitness = json::object();
  for (std::size_t i = 0; i < result.models.size(); ++i) {
    LcnnModel m = result.models[i];
    m.provenance.created_by = created_by;
    const double fitness = i < result.best_score.joints.size() ? result.best_score.joints[i] : 0.0;
    joint_fitness[m.joint] = fitness;
    json doc = ToJson(m);
    doc["evolution"] = {{"task", EvolutionTaskName(spec.task)},
                        {"optimizer", spec.optimizer},
                        {"seed", spec.seed},
                        {"generations", result.generations_done},
                        {"evaluations", result.evaluations},
                        {"fitness", fitness},
                        {"global_fitness", result.best_score.global},
                        {"evolved_joints", JointList(result.joints)}};
    const std::filesystem::path path = dir / "models" / (m.joint + ".json");
    WriteAtomically(path, doc.dump(1) + "\n");
    written.push_back(path);
  }

  std::string csv = "generation,best,mean,evaluations,best_distance_m,best_fell";
  for (int j : result.joints) {
    csv += ',';
    csv += JointName(j);
  }
  csv += "\n";
  for (const auto& r : result.history) {
    for (const std::string& field :
         {std::to_string(r.generation), CsvNumber(r.best), CsvNumber(r.mean),
          std::to_string(r.evaluations), CsvNumber(r.best_distance_m),
          std::string(r.best_fell ? "1" : "0")}) {
      csv += field;
      csv += ',';
    }
    csv.pop_back();
    for (double f : r.joint_fitness) {
      csv += ',';
      csv += CsvNumber(f);
    }
    csv += "\n";
  }
  WriteAtomically(dir / "history.csv", csv);
  written.push_back(dir / "history.csv");

  double min_joint = result.best_score.joints.empty() ? 0.0 : result.best_score.joints[0];
  for (double f : result.best_score.joints) min_joint = std::min(min_joint, f);
  const json summary = {{"format", "hexapod-evolution-summary"},
                        {"best_fitness", Number(result.best_score.global)},
                        {"min_joint_fitness", Number(min_joint)},
                        {"joint_fitness", joint_fitness},
                        {"reached_target", result.reached},
                        {"distance_m", Number(result.best_trial.distance_m)},
                        {"fell", result.best_trial.fell},
                        {"diverged", result.best_trial.diverged},
                        {"best_trial", ToJson(result.best_trial, result.joints)},
                        {"pid_reference", ToJson(result.reference.pid, result.joints)},
                        {"evaluations", result.evaluations},
                        {"generations_done", result.generations_done},
                        {"cancelled", result.cancelled},
                        {"wall_s", wall_s},
                        {"seed", spec.seed},
                        {"created_by", created_by},
                        {"spec", SpecSummaryJson(spec)}};
  WriteAtomically(dir / "summary.json", summary.dump(2) + "\n");
  written.push_back(dir / "summary.json");
  return written;
}

EvolutionDirectoryRun RunEvolutionInDirectory(const RobotEvolutionSpec& spec,
                                              const std::filesystem::path& dir,
                                              const EvolutionDirectoryOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  EvolutionDirectoryRun run;
  run.checkpoint = dir / "checkpoint.json";
  double earlier_wall_s = 0.0;
  std::optional<RobotEvolutionCheckpoint> resume;
  if (options.resume) {
    EvolutionCheckpointFile f = LoadEvolutionCheckpoint(run.checkpoint);
    run.spec = std::move(f.spec);
    run.spec.generations = spec.generations;
    earlier_wall_s = f.wall_s;
    resume = std::move(f.checkpoint);
  } else {
    run.spec = spec;
  }
  run.spec.Validate();
  ToJson(run.spec);  // refuses a spec that could not be checkpointed, before any work
  std::filesystem::create_directories(dir);
  const auto wall = [&] {
    return earlier_wall_s +
           std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  RobotEvolutionHooks hooks;
  hooks.progress = options.progress;
  hooks.cancel = options.cancel;
  hooks.resume = resume ? &*resume : nullptr;
  hooks.checkpoint = [&](const RobotEvolutionCheckpoint& cp) {
    SaveEvolutionCheckpoint(run.checkpoint, {run.spec, cp, wall()});
  };
  const std::unique_ptr<BatchEvaluator> evaluator =
      options.evaluator ? options.evaluator(run.spec) : nullptr;
  hooks.evaluator = evaluator.get();
  run.result = RunRobotEvolution(run.spec, options.workers, hooks);
  run.wall_s = wall();
  if (!run.result.cancelled) {
    run.outputs = WriteEvolutionOutputs(dir, run.spec, run.result, run.wall_s, options.created_by);
  }
  return run;
}

}  // namespace hexapod::api
