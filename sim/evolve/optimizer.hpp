#pragma once
// Black-box optimisers over real vectors (SPEC §7): the study's GA, differential evolution and
// CMA-ES behind one ask/tell interface. Pure math on Eigen; deterministic from the seed.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace hexapod {

enum class Direction { kMinimise, kMaximise };

/// A problem: dimension, initial sampling box, fitness (called with one candidate).
struct Problem {
  int dims = 2;
  Eigen::VectorXd lower, upper;  ///< where initial candidates are drawn from (uniform)
  Direction direction = Direction::kMinimise;
  std::function<double(const Eigen::VectorXd&)> fitness;
};

/// Rastrigin: f(x) = A·n + Σ (x_i² − A·cos 2πx_i); minimum 0 at x = 0. Box [−5.12, 5.12]^n.
Problem Rastrigin(int dims, double a);
/// Rastrigin of Q·x for a random rotation Q (seeded): the same landscape, no longer separable
/// along the axes, which tells coordinate-wise optimisers from rotation-invariant ones.
Problem RotatedRastrigin(int dims, double a, std::uint64_t rotation_seed);

/// An optimiser's complete state between two generations (after a Tell(), before the next
/// Ask()), as plain data: the random engine's state and named arrays of numbers (scalars are
/// arrays of one, matrices are column-major with their shape under NAME.shape). sim/ has no
/// JSON; api/evolution_codec writes this to a checkpoint file. Restoring it into an optimiser
/// made with the same config and problem continues bit for bit where the saved one stood.
struct OptimizerState {
  std::string kind;  ///< Name() of the optimiser that saved it
  /// std::mt19937_64's textual state (operator<<): exact, but only portable between builds with
  /// the same standard library.
  std::string rng_engine;
  std::map<std::string, std::vector<double>> values;
};

/// One generation at a time: Ask() the candidates, evaluate them (in any order, in parallel),
/// Tell() their fitnesses in the same order. Best() is the best seen so far. An optimiser is
/// used by one thread at a time.
class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual std::vector<Eigen::VectorXd> Ask() = 0;
  virtual void Tell(const std::vector<double>& fitness) = 0;
  virtual const Eigen::VectorXd& Best() const = 0;
  virtual double BestFitness() const = 0;
  virtual std::int64_t Evaluations() const = 0;
  virtual std::string Name() const = 0;
  /// Throws std::logic_error between an Ask() and its Tell().
  virtual OptimizerState SaveState() const = 0;
  /// Throws std::invalid_argument when the state is of another kind or does not fit this
  /// optimiser's problem (dimension, population sizes); the optimiser is then unchanged.
  virtual void RestoreState(const OptimizerState& state) = 0;
};

struct OptimizerConfig {
  std::string kind = "de";  ///< "study-ga", "de", "cmaes"
  std::uint64_t seed = 1;
  int population = 0;  ///< 0: the optimiser's default for the dimension
};

/// Throws std::invalid_argument for an unknown kind or bad settings.
std::unique_ptr<Optimizer> MakeOptimizer(const OptimizerConfig& config, const Problem& problem);

}  // namespace hexapod
