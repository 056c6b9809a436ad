#pragma once
// The study's GA for one population (SPEC §7.1), exposed so tests can inspect its population.

#include <cstdint>
#include <string>
#include <vector>

#include "sim/evolve/optimizer.hpp"
#include "sim/evolve/optimizer_internal.hpp"

namespace hexapod {

/// Steady-state GA exactly as in the study: the first Ask() returns the two random starting
/// genotypes; every later Ask() is one generation and returns ONE child, made by blending the
/// fittest member with a random other member (per-weight m uniform in [0, 1]) and mutating each
/// weight with probability 10 % by (a·r)/(0.1·generation), a uniform in [−1, 1], r in {1..5}.
/// The child joins until the population reaches max_size, then replaces the weakest member only
/// if it is strictly fitter. Fitness is never re-evaluated (the problem is assumed static).
class StudyGa : public Optimizer {
 public:
  static constexpr int kDefaultMaxSize = 20;

  /// max_size 0 → kDefaultMaxSize; must otherwise be >= 2 (throws std::invalid_argument).
  StudyGa(const Problem& problem, std::uint64_t seed, int max_size);

  std::vector<Eigen::VectorXd> Ask() override;
  void Tell(const std::vector<double>& fitness) override;
  const Eigen::VectorXd& Best() const override { return best_; }
  double BestFitness() const override { return best_fitness_; }
  std::int64_t Evaluations() const override { return evaluations_; }
  std::string Name() const override { return "study-ga"; }

  /// Current members and their (raw, un-negated) fitnesses, in insertion order.
  const std::vector<Eigen::VectorXd>& Population() const { return members_; }
  const std::vector<double>& Fitnesses() const { return fitnesses_; }
  /// Generations done so far (children asked for); the starting pair is generation 0.
  int Generation() const { return generation_; }
  int MaxSize() const { return max_size_; }

 private:
  int FittestIndex() const;
  int WeakestIndex() const;
  void Consider(const Eigen::VectorXd& x, double fitness);

  Problem problem_;
  evolve_internal::Rng rng_;
  int max_size_;
  int generation_ = 0;
  std::vector<Eigen::VectorXd> members_;
  std::vector<double> fitnesses_;
  std::vector<Eigen::VectorXd> pending_;  ///< asked, not yet told
  Eigen::VectorXd best_;
  double best_fitness_;
  std::int64_t evaluations_ = 0;
};

}  // namespace hexapod
