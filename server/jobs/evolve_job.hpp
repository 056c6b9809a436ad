#pragma once
// The evolve kind's cores, shared by `hexapod evolve` and the evolve job: optimisers on Rastrigin
// (SPEC §7.3, `--problem rastrigin`, the "problem" branch) and evolving the robot's LCNN joint
// controllers (SPEC §7.1–7.2, `--task stand|walk`, the "task" branch).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "sim/experiments/function_optimization.hpp"
#include "sim/experiments/robot_evolution.hpp"

namespace hexapod::jobs {

// --- Rastrigin -----------------------------------------------------------------------------------

/// The study document: "run" (problem, dims, A, optimizer, generations, seeds, max_evaluations,
/// rotation_seed), "summary" (median, q1, q3, fraction_below, threshold) and "runs" (seed, best,
/// location, evaluations, evaluations_to_success).
nlohmann::json RastriginStudyDocument(const FunctionStudySpec& spec, const FunctionStudy& study);
/// CSV of every run's best value per generation: seed, generation, best.
std::string RastriginCurvesCsv(const FunctionStudy& study);
/// PNG: best value so far per generation, one line per seed, log scale.
void DrawRastriginStudy(const std::string& path, const FunctionStudySpec& spec,
                        const FunctionStudy& study);

// --- robot evolution -----------------------------------------------------------------------------

/// A robot evolution as `hexapod evolve --task` flags and the task branch's fields give it. No
/// defaults here: they are the CLI's flags' and api/schemas/job_evolve.json's (the same values).
struct RobotEvolveSettings {
  EvolutionTask task = EvolutionTask::kStand;
  std::string optimizer;     ///< "study-ga", "cmaes" or "de"
  std::vector<int> joints;   ///< the evolved joints, ascending, no repeats; empty: all 18
  int generations = 0;       ///< optimiser rounds
  double seconds = 0.0;      ///< per evaluation; 0: 5 s standing, 20 s walking
  std::uint64_t seed = 0;    ///< of the optimiser and the random starting networks
  std::string crossover;     ///< study-ga's: "blend", "mean", "column", "row" or "any"
  int population = 0;        ///< cmaes/de (0: the optimiser's default)
  double init_spread = 0.0;  ///< cmaes/de's start box half-width; study-ga's perturbation
  int checkpoint_every = 0;  ///< rounds between checkpoints (0: only when cancelled, at the end)
  bool stop_at_target = true;
  std::optional<double> target;  ///< unset: DefaultEvolutionTarget(task)
  std::string walk_fitness;      ///< walk's global fitness: "distance" or "upright"
};

/// The target a task stops at when none is given: 0.9 (every joint's standing fitness) or 0.5
/// (of the PID walk's distance).
double DefaultEvolutionTarget(EvolutionTask task);

/// The RobotEvolutionSpec of `settings` on the default scenario, validated, without starting
/// networks (the caller adds spec.init and validates again). Throws std::invalid_argument with
/// the sim's message (crossover, ranges).
RobotEvolutionSpec MakeRobotEvolutionSpec(const RobotEvolveSettings& settings);

/// Throws std::invalid_argument "NAME GENERATIONS: the checkpoint already has DONE" when a run
/// resumed to `generations` would end before the checkpoint it continues. `name` names the
/// option ("--generations" for the CLI, "generations" for a job).
void CheckResumeGenerations(int generations, int done, const std::string& name);

/// PNG of an evolution: best so far and each round's mean global fitness per generation; the best
/// robot's fitness per evolved joint.
void DrawRobotEvolution(const std::string& path, const RobotEvolutionSpec& spec,
                        const RobotEvolutionResult& result);

}  // namespace hexapod::jobs
