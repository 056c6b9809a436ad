#pragma once
// Optimisers on a known function (SPEC §7.3): many seeded runs, their best value per
// generation, and how often they reach the optimum. Validates an optimiser before it is
// trusted with walking controllers.

#include <optional>
#include <vector>

#include "sim/evolve/optimizer.hpp"
#include "sim/experiments/parallel.hpp"

namespace hexapod {

struct FunctionStudySpec {
  int dims = 2;
  double a = 2.0;  ///< Rastrigin's A
  std::string optimizer = "study-ga";
  int generations = 3000;
  std::vector<std::uint64_t> seeds = {1};
  double success_below = 1e-3;  ///< a run succeeds once its best value is below this
  std::int64_t max_evaluations =
      0;  ///< stop a run after the generation that reaches this (0: no cap)
  std::uint64_t rotation_seed = 0;  ///< 0: plain Rastrigin; else RotatedRastrigin with this seed
  void Validate() const;            ///< throws std::invalid_argument naming the field
};

struct FunctionRun {
  std::uint64_t seed = 0;
  double best = 0.0;
  Eigen::VectorXd best_x;
  std::int64_t evaluations = 0;
  /// Evaluations used when the best value first went below success_below.
  std::optional<std::int64_t> evaluations_to_success;
  std::vector<double> best_per_generation;
};

struct FunctionStudy {
  std::vector<FunctionRun> runs;  ///< in the order of spec.seeds, whatever the worker count
  double median = 0.0, q1 = 0.0, q3 = 0.0;  ///< of the runs' best values
  double success_fraction = 0.0;
  bool cancelled = false;  ///< stopped by the cancel token: runs and summary are incomplete
};

/// Minimises Rastrigin(dims, a) once per seed, in parallel. `progress` counts finished seeds.
/// `cancel` is checked between seeds and every generation; once set the study stops with
/// `cancelled` true (a complete study does not depend on it).
FunctionStudy RunRastriginStudy(const FunctionStudySpec& spec, int workers,
                                const ProgressFn& progress = {},
                                const CancelToken* cancel = nullptr);

}  // namespace hexapod
