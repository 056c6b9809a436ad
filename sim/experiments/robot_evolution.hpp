#pragma once
// Evolving LCNN joint controllers of the walking robot (SPEC §7): the study's per-joint GA, or
// CMA-ES / differential evolution over every evolved joint's weights at once, each candidate
// judged by a full-robot simulation. A pure job runner: spec + seed → result, bit for bit, on
// any worker count, interrupted and resumed or not. No files here: api/evolution_codec writes
// checkpoints and outputs.

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "sim/engine/simulation.hpp"
#include "sim/evolve/optimizer.hpp"
#include "sim/evolve/study_ga.hpp"
#include "sim/experiments/evaluator.hpp"
#include "sim/learn/lcnn.hpp"
#include "sim/model/progress.hpp"

namespace hexapod {

enum class EvolutionTask {
  kStand,  ///< hold the stance START pose (no gait) for `seconds`; per-joint standing fitness
  kWalk,   ///< the tripod gait for `seconds`; distance along +Y, per-joint walking sub-fitness
};
std::string_view EvolutionTaskName(EvolutionTask task);
EvolutionTask ParseEvolutionTask(std::string_view name);  ///< "stand"|"walk"; throws

/// What one evaluation (one simulated robot) measured, before scoring.
struct RobotTrial {
  bool diverged = false;
  bool fell = false;        ///< body–ground contact (GaitMetrics::fell)
  double distance_m = 0.0;  ///< body displacement along +Y
  /// Body displacement along +Y up to the first fall, and the simulated time until it (the
  /// whole run's without one).
  double upright_distance_m = 0.0;
  double upright_s = 0.0;
  double seconds_run = 0.0;  ///< simulated time reached (less than asked when it diverged)
  /// Standing: mean |target − angle| (deg) over the final window, every joint.
  std::array<double, kJointCount> error_deg{};
  /// Walking: WalkSubFitness values, every joint (deg for Hip-1, m for Hip-2 and knee).
  std::array<double, kJointCount> sub_fitness{};
};

/// What the walking task's global fitness rewards.
enum class WalkFitness {
  kDistance,  ///< SPEC §7.2: the distance along +Y in the run, halved after a fall
  /// The distance along +Y until the first fall times the fraction of the run spent before it:
  /// a robot that tumbles forward cannot outscore one that walks (seen with kDistance: 7.9 m
  /// "walked" by falling, halved 3.95, above the PID walk's 2.85 m; with the distance before the
  /// fall alone: 2.95 m flung forward in a few seconds).
  kUpright,
};
std::string_view WalkFitnessName(WalkFitness fitness);
WalkFitness ParseWalkFitness(std::string_view name);  ///< "distance"|"upright"; throws

/// The all-PID run of the same scenario: the targets of the walking fitnesses.
struct RobotReference {
  RobotTrial pid;
};

/// A trial scored: the global fitness and one per evolved joint (in spec joint order). Every
/// fitness is maximised.
struct RobotScore {
  double global = 0.0;
  std::vector<double> joints;
};
/// Pluggable scoring: the default (DefaultRobotScore) follows SPEC §7.2.
using RobotScoreFn = std::function<RobotScore(
    const RobotTrial& trial, const RobotReference& reference, const std::vector<int>& joints)>;

/// The default scores, each in sim/evolve/fitness.hpp, a fall halving every positive value:
/// - stand: joint = StandingJointFitness(error in rad), range (0, 1]; global = their mean;
/// - walk: joint = RelativeTargetFitness(sub_fitness, the PID run's), range (0, 1]; global =
///   the distance walked (m, any real; halved after a fall), or with WalkFitness::kUpright the
///   distance walked before the first fall, and every per-joint value, × the share of the run
///   before that fall instead of halving (m, any real).
/// A diverged run scores 0 per joint and 0 (stand) or −1 m (walk) globally.
RobotScore DefaultRobotScore(EvolutionTask task, const RobotTrial& trial,
                             const RobotReference& reference, const std::vector<int>& joints,
                             WalkFitness walk_fitness = WalkFitness::kDistance);

struct RobotEvolutionSpec {
  EvolutionTask task = EvolutionTask::kStand;
  std::string optimizer = "study-ga";  ///< "study-ga", "cmaes" or "de"
  /// Joints on evolved LCNNs (flat indices, ascending, no repeats); empty means all 18. The
  /// others stay on the scenario's PIDs.
  std::vector<int> joints;
  int generations = 200;  ///< optimiser rounds (study-ga: round 1 evaluates the starting pair)
  double seconds = 0.0;   ///< simulated per evaluation; 0 → 5 s (stand) or 20 s (walk)
  std::uint64_t seed = 1;
  /// Starting networks per joint (index → models; shape, scaling and weights). A joint without
  /// any starts from random weights (RandomLcnnModel). study-ga uses every model given as a
  /// starting genotype and adds a perturbed copy when only one is given; cmaes and de centre
  /// their start on the first.
  std::map<int, std::vector<LcnnModel>> init;
  LcnnShape random_shape;  ///< shape of the random networks
  StudyGaSettings ga;  ///< study-ga's settings (freeze_at unset: frozen at `target` when standing)
  /// Perturbation of a single starting model (study-ga's second genotype) and half-width of
  /// cmaes/de's initial box around the start, in genotype units.
  double init_spread = 0.5;
  int population = 0;  ///< cmaes/de population (0: the optimiser's default)
  /// stand: the per-joint fitness every joint must reach, with no fall (0.9);
  /// walk: the distance to reach, as a fraction of the PID walk's, with no fall.
  double target = 0.9;
  WalkFitness walk_fitness = WalkFitness::kDistance;  ///< walk: the global fitness
  bool stop_at_target = true;  ///< end the run at the first round whose best reaches the target
  /// The errors are averaged over this last stretch of each run (at most the whole run; 0: the
  /// last step only, the literal "final angle" of SPEC §7.2).
  double final_window_s = 0.5;
  int checkpoint_every = 25;  ///< rounds between checkpoints (0: only when cancelled)
  Scenario scenario;          ///< the world, the PIDs of the other joints, the gait
  RobotScoreFn score;         ///< empty: DefaultRobotScore(task, ...)

  double Seconds() const;
  std::vector<int> Joints() const;  ///< joints, or all 18
  /// Throws std::invalid_argument naming the field (QuickStep is refused: its global RNG would
  /// make parallel evaluations depend on scheduling).
  void Validate() const;
};

/// One optimiser round.
struct GenerationRecord {
  int generation = 0;                 ///< 1-based round
  double best = 0.0;                  ///< best global fitness so far
  double mean = 0.0;                  ///< mean global fitness of this round's candidates
  std::vector<double> joint_fitness;  ///< the best robot so far, per evolved joint
  std::int64_t evaluations = 0;       ///< so far
  double best_distance_m = 0.0;       ///< the best robot's
  bool best_fell = false;
};

/// Everything needed to continue a run exactly: the rounds done, the optimiser's state (its RNG
/// included) and the record so far. Saved after a round, never in the middle of one.
struct RobotEvolutionCheckpoint {
  int generation = 0;  ///< rounds done
  OptimizerState optimizer;
  std::vector<GenerationRecord> history;
  Eigen::VectorXd best_genotype;  ///< the best robot's weights, all evolved joints concatenated
  RobotTrial best_trial;
  RobotScore best_score;
};

struct RobotEvolutionResult {
  std::vector<int> joints;
  /// The best robot's network per evolved joint (spec joint order): the scaling and shape of its
  /// start, the evolved weights; provenance.seed = the run's seed.
  std::vector<LcnnModel> models;
  RobotTrial best_trial;
  RobotScore best_score;
  bool reached = false;  ///< the best robot reaches spec.target
  RobotReference reference;
  std::vector<GenerationRecord> history;
  std::int64_t evaluations = 0;
  int generations_done = 0;
  bool cancelled = false;  ///< stopped by the cancel token; the last checkpoint was sent
};

struct EvolutionProgress {
  int generation = 0, generations = 0;
  double best = 0.0, mean = 0.0;
  std::int64_t evaluations = 0;
};

/// Callbacks and resumption. Every callback runs on the thread that called RunRobotEvolution.
struct RobotEvolutionHooks {
  std::function<void(const EvolutionProgress&)> progress;  ///< after every round
  const CancelToken* cancel = nullptr;                     ///< checked during and between rounds
  /// Gets a checkpoint every spec.checkpoint_every rounds, after the last round and when
  /// cancelled (then of the last complete round).
  std::function<void(const RobotEvolutionCheckpoint&)> checkpoint;
  /// Continue from here instead of starting afresh (the spec must be the one it was made with).
  const RobotEvolutionCheckpoint* resume = nullptr;
  /// Where the candidates are simulated; null: a ThreadEvaluator on `workers` threads. A remote
  /// evaluator must run RobotTrialItem of this same spec.
  BatchEvaluator* evaluator = nullptr;
};

/// Runs the evolution. The candidates of a round are simulated in parallel on `workers` threads
/// (0: one per core), one Simulation per worker at a time, or by hooks.evaluator; the result
/// depends on neither. Throws std::invalid_argument for a bad spec or checkpoint.
RobotEvolutionResult RunRobotEvolution(const RobotEvolutionSpec& spec, int workers,
                                       const RobotEvolutionHooks& hooks = {});

/// One candidate's evaluation as a batch item, exactly what RunRobotEvolution evaluates: the
/// input is the candidate's weights (every evolved joint's matrix, column-major, concatenated in
/// joint order, as the optimisers see them), the result EncodeTrial of its simulated trial. A
/// remote evaluator builds it from the same spec in each of its processes. Validates the spec.
ItemFn RobotTrialItem(const RobotEvolutionSpec& spec);
/// A trial as numbers (kRobotTrialNumbers of them) and back, bit for bit. DecodeTrial throws
/// std::invalid_argument for a vector of another size.
inline constexpr std::size_t kRobotTrialNumbers = 6 + 2 * kJointCount;
ItemData EncodeTrial(const RobotTrial& trial);
RobotTrial DecodeTrial(const ItemData& numbers);

/// Simulates one robot with `models` on spec.Joints() (same order) and measures it.
RobotTrial RunRobotTrial(const RobotEvolutionSpec& spec, const std::vector<LcnnModel>& models);
/// The all-PID run of the spec's scenario and task.
RobotReference RunRobotReference(const RobotEvolutionSpec& spec);

/// A random network for `joint`: each cluster's centre uniform in [−1, 1]ⁿ, W = 2·I plus
/// uniform noise in ±1 (ridges about one unit wide), v uniform in [−1, 1]; inputs scaled by
/// 1/90 per degree, 1/50 per newton and 1/200 per deg/s, torque by 5 N·m around 0.
LcnnModel RandomLcnnModel(const LcnnShape& shape, int joint, std::uint64_t seed);

}  // namespace hexapod
