// Rastrigin and the optimiser factory (SPEC §7).

#include "sim/evolve/optimizer.hpp"

#include <Eigen/QR>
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

Problem RotatedRastrigin(int dims, double a, std::uint64_t rotation_seed) {
  Problem problem = Rastrigin(dims, a);
  // Q from the QR factorisation of a Gaussian matrix: a uniformly random rotation (up to signs).
  evolve_internal::Rng rng(rotation_seed);
  Eigen::MatrixXd g(dims, dims);
  for (Eigen::Index i = 0; i < g.size(); ++i) g.data()[i] = rng.Normal();
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(g).householderQ();
  problem.fitness = [plain = problem.fitness, q](const Eigen::VectorXd& x) { return plain(q * x); };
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
