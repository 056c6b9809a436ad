// Evolving LCNN joint controllers (SPEC §7): the round loop, one simulated robot per candidate.

#include "sim/experiments/robot_evolution.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "sim/control/lcnn_controller.hpp"
#include "sim/evolve/fitness.hpp"

namespace hexapod {
namespace {

constexpr double kTwoPi = 2.0 * 3.14159265358979323846;

// SplitMix64: independent seeds for the random starting networks from one run seed.
std::uint64_t MixSeed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Per evolved joint: the model whose shape and scaling the evolved weights use, and the
// starting genotypes.
struct Setup {
  std::vector<int> joints;
  std::vector<LcnnModel> base;
  std::vector<std::vector<Eigen::MatrixXd>> starts;
  Eigen::Index total = 0;  // weights of all evolved joints
};

Setup MakeSetup(const RobotEvolutionSpec& spec) {
  Setup s;
  s.joints = spec.Joints();
  for (std::size_t i = 0; i < s.joints.size(); ++i) {
    const int joint = s.joints[i];
    std::vector<Eigen::MatrixXd> starts;
    LcnnModel base;
    const auto it = spec.init.find(joint);
    if (it != spec.init.end() && !it->second.empty()) {
      base = it->second.front();
      for (const LcnnModel& m : it->second) starts.push_back(m.net.params());
    } else {
      base = RandomLcnnModel(spec.random_shape, joint, MixSeed(spec.seed, 2 * joint));
      starts.push_back(base.net.params());
      if (spec.optimizer == "study-ga") {
        starts.push_back(
            RandomLcnnModel(spec.random_shape, joint, MixSeed(spec.seed, 2 * joint + 1))
                .net.params());
      }
    }
    if (spec.optimizer == "study-ga" && starts.size() == 1) {
      // One start given: the second genotype is a perturbed copy of it.
      evolve_internal::Rng rng(MixSeed(spec.seed, 1000 + joint));
      Eigen::MatrixXd copy = starts[0];
      for (Eigen::Index k = 0; k < copy.size(); ++k) {
        copy.data()[k] += rng.Uniform(-spec.init_spread, spec.init_spread);
      }
      starts.push_back(std::move(copy));
    }
    base.joint = JointName(joint);
    s.total += base.net.params().size();
    s.base.push_back(std::move(base));
    s.starts.push_back(std::move(starts));
  }
  // study-ga needs as many starts in every population: keep the smallest count.
  if (spec.optimizer == "study-ga") {
    std::size_t count = s.starts[0].size();
    for (const auto& st : s.starts) count = std::min(count, st.size());
    for (auto& st : s.starts) st.resize(count);
  }
  return s;
}

// The evolved joints' networks for one candidate (setup.total weights, concatenated,
// column-major each).
std::vector<LcnnModel> ModelsOf(const Setup& setup, const double* candidate) {
  std::vector<LcnnModel> models = setup.base;
  Eigen::Index at = 0;
  for (LcnnModel& m : models) {
    Eigen::MatrixXd& p = m.net.params();
    p = Eigen::Map<const Eigen::MatrixXd>(candidate + at, p.rows(), p.cols());
    at += p.size();
  }
  return models;
}

Eigen::VectorXd Concatenate(const std::vector<Eigen::MatrixXd>& genotypes, Eigen::Index total) {
  Eigen::VectorXd x(total);
  Eigen::Index at = 0;
  for (const auto& g : genotypes) {
    x.segment(at, g.size()) = Eigen::Map<const Eigen::VectorXd>(g.data(), g.size());
    at += g.size();
  }
  return x;
}

RobotTrial Simulate(const RobotEvolutionSpec& spec, const std::vector<int>& joints,
                    const std::vector<LcnnModel>& models) {
  Scenario scenario = spec.scenario;
  scenario.walk = spec.task == EvolutionTask::kWalk;
  Simulation sim(scenario);
  for (std::size_t i = 0; i < joints.size() && i < models.size(); ++i) {
    sim.controllers().RequestSwap(joints[i], std::make_unique<LcnnController>(models[i]));
  }
  const double dt = scenario.physics.dt_s;
  const auto total_steps = static_cast<std::int64_t>(std::llround(spec.Seconds() / dt));
  const std::int64_t window_steps =
      std::max<std::int64_t>(1, std::llround(std::min(spec.final_window_s, spec.Seconds()) / dt));
  RobotTrial trial;
  std::array<double, kJointCount> error_sum{};
  std::int64_t error_count = 0;
  WalkSubFitness sub;
  const auto sample = [&](const Simulation& s) {
    if (spec.task == EvolutionTask::kWalk) {
      WalkStepSample w;
      const SensorFrame& f = s.sensors();
      for (int j = 0; j < kJointCount; ++j) w.angle_deg[j] = RadToDeg(f.angle[j]);
      for (int leg = 0; leg < kLegCount; ++leg) {
        w.swing[leg] = s.phase(leg) == LegPhase::kSwing;
        w.loaded[leg] = f.foot_contact[leg];
        w.foot_forward_m[leg] = f.foot_position[leg].y() - f.body_position.y();
      }
      sub.Add(w);
    }
    if (s.steps() > total_steps - window_steps) {
      for (int j = 0; j < kJointCount; ++j) {
        // Wrapped to ±180°: a joint that spun round is as far off as its angle says.
        const double e = std::remainder(s.targets()[j] - s.sensors().angle[j], kTwoPi);
        error_sum[j] += std::abs(RadToDeg(e));
      }
      ++error_count;
    }
  };
  sample(sim);
  const GaitMetrics metrics = RunWalk(sim, spec.Seconds(), sample);
  trial.diverged = sim.divergence().has_value();
  trial.fell = metrics.fell;
  trial.distance_m = metrics.distance_m;
  trial.upright_distance_m = metrics.fall_distance_m.value_or(trial.distance_m);
  trial.upright_s = metrics.fall_time_s.value_or(sim.time_s());
  trial.seconds_run = sim.time_s();
  for (int j = 0; j < kJointCount; ++j) {
    // A run that stopped early never reached the window: its error counts as 180°.
    trial.error_deg[j] = error_count > 0 && !trial.diverged
                             ? error_sum[j] / static_cast<double>(error_count)
                             : 180.0;
  }
  trial.sub_fitness = sub.Values();
  return trial;
}

// The batch item of one candidate; `spec` and `setup` must outlive it.
ItemFn TrialItem(const RobotEvolutionSpec& spec, const Setup& setup) {
  return [&spec, &setup](std::size_t, const ItemData& weights) {
    if (weights.size() != static_cast<std::size_t>(setup.total)) {
      throw std::invalid_argument("candidate: expected " + std::to_string(setup.total) +
                                  " weights, got " + std::to_string(weights.size()));
    }
    return EncodeTrial(Simulate(spec, setup.joints, ModelsOf(setup, weights.data())));
  };
}

bool Reached(const RobotEvolutionSpec& spec, const RobotTrial& trial, const RobotScore& score,
             const RobotReference& reference) {
  if (trial.diverged || trial.fell) return false;
  if (spec.task == EvolutionTask::kStand) {
    return std::all_of(score.joints.begin(), score.joints.end(),
                       [&](double f) { return f >= spec.target; });
  }
  return trial.distance_m >= spec.target * reference.pid.distance_m;
}

double Mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

}  // namespace

std::string_view EvolutionTaskName(EvolutionTask task) {
  return task == EvolutionTask::kStand ? "stand" : "walk";
}

EvolutionTask ParseEvolutionTask(std::string_view name) {
  if (name == "stand") return EvolutionTask::kStand;
  if (name == "walk") return EvolutionTask::kWalk;
  throw std::invalid_argument("task: expected stand or walk, got '" + std::string(name) + "'");
}

std::string_view WalkFitnessName(WalkFitness fitness) {
  return fitness == WalkFitness::kDistance ? "distance" : "upright";
}

WalkFitness ParseWalkFitness(std::string_view name) {
  if (name == "distance") return WalkFitness::kDistance;
  if (name == "upright") return WalkFitness::kUpright;
  throw std::invalid_argument("walk_fitness: expected distance or upright, got '" +
                              std::string(name) + "'");
}

RobotScore DefaultRobotScore(EvolutionTask task, const RobotTrial& trial,
                             const RobotReference& reference, const std::vector<int>& joints,
                             WalkFitness walk_fitness) {
  RobotScore score;
  if (trial.diverged) {
    score.joints.assign(joints.size(), 0.0);
    score.global = task == EvolutionTask::kStand ? 0.0 : -1.0;
    return score;
  }
  const bool upright = task == EvolutionTask::kWalk && walk_fitness == WalkFitness::kUpright;
  // Upright walking scales every fitness by the share of the run before the first fall instead
  // of halving it: the study GA selects on the joints' fitnesses, not the global one.
  const double upright_share =
      trial.seconds_run > 0.0 ? std::clamp(trial.upright_s / trial.seconds_run, 0.0, 1.0) : 0.0;
  const auto penalised = [&](double f) {
    return upright ? f * upright_share : FallPenalised(f, trial.fell);
  };
  for (int j : joints) {
    const double f =
        task == EvolutionTask::kStand
            ? StandingJointFitness(DegToRad(trial.error_deg[j]))
            : RelativeTargetFitness(trial.sub_fitness[j], reference.pid.sub_fitness[j]);
    score.joints.push_back(penalised(f));
  }
  if (task == EvolutionTask::kStand) {
    score.global = Mean(score.joints);
  } else {
    score.global =
        penalised(WalkDistanceFitness(upright ? trial.upright_distance_m : trial.distance_m));
  }
  return score;
}

double RobotEvolutionSpec::Seconds() const {
  if (seconds > 0.0) return seconds;
  return task == EvolutionTask::kStand ? 5.0 : 20.0;
}

std::vector<int> RobotEvolutionSpec::Joints() const {
  if (!joints.empty()) return joints;
  std::vector<int> all(kJointCount);
  std::iota(all.begin(), all.end(), 0);
  return all;
}

void RobotEvolutionSpec::Validate() const {
  if (optimizer != "study-ga" && optimizer != "cmaes" && optimizer != "de") {
    throw std::invalid_argument("optimizer: expected study-ga, cmaes or de, got '" + optimizer +
                                "'");
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i] < 0 || joints[i] >= kJointCount) {
      throw std::invalid_argument("joints: " + std::to_string(joints[i]) + " is not a joint");
    }
    if (i > 0 && joints[i] <= joints[i - 1]) {
      throw std::invalid_argument("joints: must be ascending without repeats");
    }
  }
  if (generations < 1 || generations > 10'000'000) {
    throw std::invalid_argument("generations must be in 1..10000000");
  }
  if (!(seconds >= 0.0 && seconds <= 3600.0)) {
    throw std::invalid_argument("seconds must be in [0, 3600] (0: the task's default)");
  }
  if (!(init_spread >= 0.0 && std::isfinite(init_spread))) {
    throw std::invalid_argument("init_spread must be finite and >= 0");
  }
  if (population < 0) throw std::invalid_argument("population must be >= 0 (0: default)");
  if (!std::isfinite(target)) throw std::invalid_argument("target must be finite");
  if (!(final_window_s >= 0.0 && std::isfinite(final_window_s))) {
    throw std::invalid_argument("final_window_s must be finite and >= 0");
  }
  if (checkpoint_every < 0) throw std::invalid_argument("checkpoint_every must be >= 0");
  if (scenario.physics.solver != Solver::kStep) {
    throw std::invalid_argument(
        "scenario.physics.solver: evolution needs the step solver (QuickStep's process-global "
        "RNG would make parallel evaluations depend on thread timing)");
  }
  scenario.Validate();
  random_shape.Validate();
  ga.Validate();
  for (const auto& [joint, models] : init) {
    const std::vector<int> all = Joints();
    if (std::find(all.begin(), all.end(), joint) == all.end()) {
      throw std::invalid_argument("init: " + JointName(joint) + " is not an evolved joint");
    }
    for (const LcnnModel& m : models) {
      m.Validate();
      const LcnnShape& shape = m.net.shape();
      const LcnnShape& first = models.front().net.shape();
      if (shape.inputs != first.inputs || shape.clusters != first.clusters) {
        throw std::invalid_argument("init: the models of " + JointName(joint) +
                                    " must share one shape");
      }
      if (shape.inputs != 6 && shape.inputs != kLcnnMaxInputs) {
        throw std::invalid_argument("init: " + JointName(joint) + " needs 6 or 9 inputs");
      }
    }
  }
}

LcnnModel RandomLcnnModel(const LcnnShape& shape, int joint, std::uint64_t seed) {
  shape.Validate();
  evolve_internal::Rng rng(seed);
  const int n = shape.inputs;
  Eigen::MatrixXd params(shape.RowsPerCluster(), shape.clusters);
  for (int c = 0; c < shape.clusters; ++c) {
    for (int i = 0; i < n * n; ++i) {
      params(i, c) = (i / n == i % n ? 2.0 : 0.0) + rng.Uniform(-1.0, 1.0);
    }
    for (int i = 0; i < n; ++i) params(n * n + i, c) = rng.Uniform(-1.0, 1.0);
    params(n * n + n, c) = rng.Uniform(-1.0, 1.0);
  }
  LcnnModel m;
  m.net = Lcnn(shape, std::move(params));
  m.scaling.in_offset = Eigen::VectorXd::Zero(n);
  m.scaling.in_scale.resize(n);
  for (int i = 0; i < n; ++i) {
    m.scaling.in_scale[i] = i < 3 ? 1.0 / 90.0 : i < 6 ? 1.0 / 50.0 : 1.0 / 200.0;
  }
  m.scaling.out_offset = 0.0;
  m.scaling.out_scale = 5.0;
  m.joint = JointName(joint);
  m.provenance.seed = seed;
  return m;
}

ItemFn RobotTrialItem(const RobotEvolutionSpec& spec) {
  spec.Validate();
  // The item owns its spec and setup: it outlives this call, on other threads or processes.
  struct Owned {
    RobotEvolutionSpec spec;
    Setup setup;
    ItemFn item;
  };
  auto owned = std::make_shared<Owned>();
  owned->spec = spec;
  owned->setup = MakeSetup(owned->spec);
  owned->item = TrialItem(owned->spec, owned->setup);
  return
      [owned](std::size_t index, const ItemData& weights) { return owned->item(index, weights); };
}

ItemData EncodeTrial(const RobotTrial& trial) {
  ItemData v;
  v.reserve(kRobotTrialNumbers);
  v.push_back(trial.diverged ? 1.0 : 0.0);
  v.push_back(trial.fell ? 1.0 : 0.0);
  v.push_back(trial.distance_m);
  v.push_back(trial.seconds_run);
  v.push_back(trial.upright_distance_m);
  v.push_back(trial.upright_s);
  v.insert(v.end(), trial.error_deg.begin(), trial.error_deg.end());
  v.insert(v.end(), trial.sub_fitness.begin(), trial.sub_fitness.end());
  return v;
}

RobotTrial DecodeTrial(const ItemData& v) {
  if (v.size() != kRobotTrialNumbers) {
    throw std::invalid_argument("trial: expected " + std::to_string(kRobotTrialNumbers) +
                                " numbers, got " + std::to_string(v.size()));
  }
  RobotTrial trial;
  trial.diverged = v[0] != 0.0;
  trial.fell = v[1] != 0.0;
  trial.distance_m = v[2];
  trial.seconds_run = v[3];
  trial.upright_distance_m = v[4];
  trial.upright_s = v[5];
  std::copy_n(v.begin() + 6, kJointCount, trial.error_deg.begin());
  std::copy_n(v.begin() + 6 + kJointCount, kJointCount, trial.sub_fitness.begin());
  return trial;
}

RobotTrial RunRobotTrial(const RobotEvolutionSpec& spec, const std::vector<LcnnModel>& models) {
  return Simulate(spec, spec.Joints(), models);
}

RobotReference RunRobotReference(const RobotEvolutionSpec& spec) {
  return RobotReference{Simulate(spec, {}, {})};
}

RobotEvolutionResult RunRobotEvolution(const RobotEvolutionSpec& spec, int workers,
                                       const RobotEvolutionHooks& hooks) {
  spec.Validate();
  const Setup setup = MakeSetup(spec);
  const std::vector<int>& joints = setup.joints;
  const auto score_of = [&](const RobotTrial& trial, const RobotReference& reference) {
    RobotScore s = spec.score
                       ? spec.score(trial, reference, joints)
                       : DefaultRobotScore(spec.task, trial, reference, joints, spec.walk_fitness);
    if (s.joints.size() != joints.size()) {
      throw std::invalid_argument("score: needs one fitness per evolved joint");
    }
    return s;
  };

  // The optimiser: per-joint populations, or one vector of every evolved weight.
  std::unique_ptr<Optimizer> optimizer;
  StudyGa* study_ga = nullptr;
  if (spec.optimizer == "study-ga") {
    StudyGaSettings ga = spec.ga;
    if (!ga.freeze_at && spec.task == EvolutionTask::kStand) ga.freeze_at = spec.target;
    auto owned = std::make_unique<StudyGa>(setup.starts, Direction::kMaximise, spec.seed, ga);
    study_ga = owned.get();
    optimizer = std::move(owned);
  } else {
    std::vector<Eigen::MatrixXd> centre;
    for (const auto& st : setup.starts) centre.push_back(st.front());
    Problem problem;
    problem.dims = static_cast<int>(setup.total);
    const Eigen::VectorXd c = Concatenate(centre, setup.total);
    problem.lower = c.array() - spec.init_spread;
    problem.upper = c.array() + spec.init_spread;
    problem.direction = Direction::kMaximise;
    optimizer = MakeOptimizer({spec.optimizer, spec.seed, spec.population}, problem);
  }

  RobotEvolutionResult result;
  result.joints = joints;
  result.reference = RunRobotReference(spec);
  RobotEvolutionCheckpoint state;  // the record after the last complete round
  if (hooks.resume != nullptr) {
    const RobotEvolutionCheckpoint& cp = *hooks.resume;
    if (cp.generation < 0 || cp.generation > spec.generations ||
        static_cast<std::size_t>(cp.generation) != cp.history.size() ||
        (cp.generation > 0 && cp.best_genotype.size() != setup.total)) {
      throw std::invalid_argument("checkpoint: does not fit this spec");
    }
    optimizer->RestoreState(cp.optimizer);
    state = cp;
  } else {
    state.optimizer = optimizer->SaveState();
  }
  const auto reached = [&] {
    return state.generation > 0 &&
           Reached(spec, state.best_trial, state.best_score, result.reference);
  };
  const auto cancelled = [&] { return hooks.cancel != nullptr && hooks.cancel->load(); };

  ThreadEvaluator threads(workers);
  BatchEvaluator& evaluator = hooks.evaluator != nullptr ? *hooks.evaluator : threads;
  const ItemFn trial_item = TrialItem(spec, setup);

  bool sent = hooks.resume != nullptr;  // the latest state has gone to the checkpoint hook
  while (state.generation < spec.generations && !(spec.stop_at_target && reached())) {
    if (cancelled()) {
      result.cancelled = true;
      break;
    }
    // 1. Ask, and simulate every candidate (in parallel; each result lands in its own slot).
    const std::vector<Eigen::VectorXd> candidates = optimizer->Ask();
    std::vector<ItemData> inputs;
    inputs.reserve(candidates.size());
    for (const Eigen::VectorXd& c : candidates) inputs.emplace_back(c.data(), c.data() + c.size());
    std::vector<ItemData> outputs;
    const bool complete =
        evaluator.Evaluate(candidates.size(), inputs, trial_item, outputs, {}, hooks.cancel);
    if (!complete) {
      // Drop the half-done round: the checkpoint is the state before its Ask().
      result.cancelled = true;
      break;
    }
    std::vector<RobotTrial> trials;
    for (const ItemData& o : outputs) trials.push_back(DecodeTrial(o));
    // 2. Score and tell, in candidate order.
    std::vector<RobotScore> scores;
    std::vector<double> global;
    for (const RobotTrial& t : trials) {
      scores.push_back(score_of(t, result.reference));
      global.push_back(scores.back().global);
    }
    if (study_ga != nullptr) {
      std::vector<std::vector<double>> per_joint;
      for (const RobotScore& s : scores) per_joint.push_back(s.joints);
      study_ga->TellPerPopulation(global, per_joint);
    } else {
      optimizer->Tell(global);
    }
    // 3. Record: the best robot so far (the earliest wins ties), this round's mean.
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      if ((state.generation == 0 && k == 0) || scores[k].global > state.best_score.global) {
        state.best_genotype = candidates[k];
        state.best_trial = trials[k];
        state.best_score = scores[k];
      }
    }
    ++state.generation;
    GenerationRecord record;
    record.generation = state.generation;
    record.best = state.best_score.global;
    record.mean = Mean(global);
    record.joint_fitness = state.best_score.joints;
    record.evaluations = optimizer->Evaluations();
    record.best_distance_m = state.best_trial.distance_m;
    record.best_fell = state.best_trial.fell;
    state.history.push_back(record);
    state.optimizer = optimizer->SaveState();
    sent = false;
    if (hooks.progress) {
      hooks.progress(
          {state.generation, spec.generations, record.best, record.mean, record.evaluations});
    }
    if (hooks.checkpoint && spec.checkpoint_every > 0 &&
        state.generation % spec.checkpoint_every == 0) {
      hooks.checkpoint(state);
      sent = true;
    }
  }
  if (hooks.checkpoint && !sent) hooks.checkpoint(state);

  result.history = state.history;
  result.generations_done = state.generation;
  result.evaluations = state.history.empty() ? 0 : state.history.back().evaluations;
  result.best_trial = state.best_trial;
  result.best_score = state.best_score;
  result.reached = reached();
  if (state.best_genotype.size() == setup.total) {
    result.models = ModelsOf(setup, state.best_genotype.data());
    for (LcnnModel& m : result.models) {
      const std::string data = m.provenance.data_sha256;  // the start's training data
      m.provenance = LcnnProvenance{};
      m.provenance.data_sha256 = data;
      m.provenance.seed = spec.seed;
    }
  }
  return result;
}

}  // namespace hexapod
