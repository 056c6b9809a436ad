// Rastrigin and the optimiser factory (SPEC §7).

#include "sim/evolve/optimizer.hpp"

#include <cmath>
#include <stdexcept>

#include "sim/evolve/optimizer_internal.hpp"

namespace hexapod {

Problem Rastrigin(int dims, double a) {
  if (dims < 1) throw std::invalid_argument("Rastrigin: dims must be >= 1");
  Problem problem;
  problem.dims = dims;
  problem.lower = Eigen::VectorXd::Constant(dims, -5.12);
  problem.upper = Eigen::VectorXd::Constant(dims, 5.12);
  problem.direction = Direction::kMinimise;
  problem.fitness = [a](const Eigen::VectorXd& x) {
    constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
    double sum = a * static_cast<double>(x.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) sum += x[i] * x[i] - a * std::cos(kTwoPi * x[i]);
    return sum;
  };
  return problem;
}

namespace {

void ValidateProblem(const Problem& problem) {
  if (problem.dims < 1) throw std::invalid_argument("MakeOptimizer: problem.dims must be >= 1");
  if (problem.lower.size() != problem.dims || problem.upper.size() != problem.dims) {
    throw std::invalid_argument(
        "MakeOptimizer: problem.lower/upper must have problem.dims entries");
  }
  if (!problem.lower.allFinite() || !problem.upper.allFinite() ||
      (problem.upper.array() < problem.lower.array()).any()) {
    throw std::invalid_argument("MakeOptimizer: need finite lower <= upper");
  }
}

}  // namespace

std::unique_ptr<Optimizer> MakeOptimizer(const OptimizerConfig& config, const Problem& problem) {
  ValidateProblem(problem);
  if (config.population < 0) {
    throw std::invalid_argument("MakeOptimizer: population must be >= 0 (0 = default)");
  }
  if (config.kind == "study-ga") return evolve_internal::MakeStudyGa(config, problem);
  if (config.kind == "de") return evolve_internal::MakeDifferentialEvolution(config, problem);
  if (config.kind == "cmaes") return evolve_internal::MakeCmaEs(config, problem);
  throw std::invalid_argument("MakeOptimizer: unknown kind '" + config.kind +
                              "' (known: study-ga, de, cmaes)");
}

}  // namespace hexapod
