#pragma once
// Internals shared by the optimisers (not part of the public API): a portable random source,
// fitness-to-score conversion and the per-kind factories used by MakeOptimizer.

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>

#include "sim/evolve/optimizer.hpp"

namespace hexapod::evolve_internal {

/// Random numbers from std::mt19937_64 with our own transforms: std:: distributions are
/// implementation-defined, and every run must be reproducible bit for bit from its seed.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Integer uniform in [lo, hi] (inclusive); the bias of the scaling is < 2^-40 here.
  int UniformInt(int lo, int hi) {
    const double span = static_cast<double>(hi - lo + 1);
    return lo + static_cast<int>(Uniform() * span);
  }

  /// Standard normal by Box–Muller; the second value of each pair is kept for the next call.
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - Uniform();  // (0, 1]: log stays finite
    const double u2 = Uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    const double angle = 2.0 * 3.14159265358979323846 * u2;
    spare_ = radius * std::sin(angle);
    has_spare_ = true;
    return radius * std::cos(angle);
  }

  /// A vector uniform in the box [lower, upper].
  Eigen::VectorXd UniformInBox(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
    Eigen::VectorXd x(lower.size());
    for (Eigen::Index i = 0; i < x.size(); ++i) x[i] = Uniform(lower[i], upper[i]);
    return x;
  }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

/// Higher is better whatever the direction; NaN ranks below everything.
inline double Score(Direction direction, double fitness) {
  if (std::isnan(fitness)) return -std::numeric_limits<double>::infinity();
  return direction == Direction::kMaximise ? fitness : -fitness;
}

/// The worst possible fitness for a direction (BestFitness() before any Tell()).
inline double WorstFitness(Direction direction) {
  return direction == Direction::kMaximise ? -std::numeric_limits<double>::infinity()
                                           : std::numeric_limits<double>::infinity();
}

std::unique_ptr<Optimizer> MakeStudyGa(const OptimizerConfig& config, const Problem& problem);
std::unique_ptr<Optimizer> MakeDifferentialEvolution(const OptimizerConfig& config,
                                                     const Problem& problem);
std::unique_ptr<Optimizer> MakeCmaEs(const OptimizerConfig& config, const Problem& problem);

}  // namespace hexapod::evolve_internal
