#pragma once
// The study's GA (SPEC §7.1): one population per joint (or a single one for a test function),
// one child per population per generation, exposed so tests can inspect its populations.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sim/evolve/optimizer.hpp"
#include "sim/evolve/optimizer_internal.hpp"

namespace hexapod {

/// How a child's weights come from its two parents A (the fittest) and B (a random other).
enum class Crossover {
  kBlend,   ///< C = m·A + (1 − m)·B per weight, m uniform in [0, 1] drawn per weight
  kMean,    ///< C = (A + B)/2
  kColumn,  ///< single point by column: columns < c from A, the rest from B, c in 1..cols−1
  kRow,     ///< single point by row: rows < c from A, the rest from B, c in 1..rows−1
  kAny,     ///< one of blend, column, row, drawn per child
};
std::string_view CrossoverName(Crossover crossover);
/// "blend", "mean", "column", "row", "any"; throws std::invalid_argument naming the known ones.
Crossover ParseCrossover(std::string_view name);

/// The mutation's random factor a in ±(a·r)/(0.1·generation).
enum class MutationDraw {
  kSymmetric,  ///< a uniform in [−1, 1]
  kFloored,    ///< |a| uniform in [0.1, 1] with a random sign: never a vanishing step
};

struct StudyGaSettings {
  int max_size = 20;  ///< population cap (>= 2)
  Crossover crossover = Crossover::kBlend;
  MutationDraw mutation = MutationDraw::kSymmetric;
  double mutation_probability = 0.1;  ///< per weight
  /// A population whose fittest member reaches this (>= when maximising, <= when minimising)
  /// is frozen ("evolved"): its child is a copy of that member and nothing in it changes again.
  std::optional<double> freeze_at;
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// Steady-state GA exactly as in the study. The first Ask() returns the starting genotypes (two
/// random ones in the Rastrigin form); every later Ask() is one generation and returns ONE
/// candidate: one child per population, made from the population's fittest member and a
/// uniformly random other member by the configured crossover, then mutating each weight with
/// probability 10 % by ±(a·r)/(0.1·generation), r in {1..5}. Each child joins its population
/// until the population reaches max_size, then replaces the weakest member only if strictly
/// fitter. Fitness is never re-evaluated.
///
/// A candidate is every population's genotype flattened column-major and concatenated, in
/// population order. Tell() gives every population the candidate's one fitness;
/// TellPerPopulation() gives each its own (per joint) plus the candidate's global fitness,
/// which Best() and BestFitness() follow: Best() is the best candidate ever evaluated.
class StudyGa : public Optimizer {
 public:
  static constexpr int kDefaultMaxSize = 20;

  /// Rastrigin form: one population of dims × 1 genotypes, two random starting genotypes in the
  /// problem's box, blend crossover. max_size 0 → kDefaultMaxSize; must otherwise be >= 2
  /// (throws std::invalid_argument).
  StudyGa(const Problem& problem, std::uint64_t seed, int max_size);
  /// Per-joint form: starts[p] holds population p's starting genotypes, at least two, all of
  /// population p's shape; every population has the same number of them. Throws
  /// std::invalid_argument on an empty or inconsistent start or bad settings.
  StudyGa(std::vector<std::vector<Eigen::MatrixXd>> starts, Direction direction, std::uint64_t seed,
          const StudyGaSettings& settings);

  std::vector<Eigen::VectorXd> Ask() override;
  void Tell(const std::vector<double>& fitness) override;
  /// global[k]: candidate k's fitness; per_population[k][p]: population p's share of it.
  void TellPerPopulation(const std::vector<double>& global,
                         const std::vector<std::vector<double>>& per_population);
  const Eigen::VectorXd& Best() const override { return best_; }
  double BestFitness() const override { return best_fitness_; }
  std::int64_t Evaluations() const override { return evaluations_; }
  std::string Name() const override { return "study-ga"; }
  OptimizerState SaveState() const override;
  void RestoreState(const OptimizerState& state) override;

  int PopulationCount() const { return static_cast<int>(populations_.size()); }
  /// Population p's members and their fitnesses, in insertion order (replacement keeps slots).
  const std::vector<Eigen::MatrixXd>& Members(int p) const { return populations_[p].members; }
  const std::vector<double>& MemberFitnesses(int p) const { return populations_[p].fitness; }
  bool Frozen(int p) const { return populations_[p].frozen; }
  /// Population p's fittest member (ties: the earliest).
  const Eigen::MatrixXd& Fittest(int p) const;
  double FittestFitness(int p) const;

  /// Single-population views (population 0 flattened), kept for the Rastrigin form.
  std::vector<Eigen::VectorXd> Population() const;
  const std::vector<double>& Fitnesses() const { return populations_[0].fitness; }
  /// Generations done so far (children asked for); the starting genotypes are generation 0.
  int Generation() const { return generation_; }
  int MaxSize() const { return settings_.max_size; }

 private:
  struct Pool {
    Eigen::Index rows = 0, cols = 0;
    std::vector<Eigen::MatrixXd> members;
    std::vector<double> fitness;
    bool frozen = false;
  };
  int FittestIndex(const Pool& pop) const;
  int WeakestIndex(const Pool& pop) const;
  Eigen::MatrixXd MakeChild(const Pool& pop);
  void Join(Pool& pop, const Eigen::MatrixXd& genotype, double fitness);
  Eigen::VectorXd Concatenate(const std::vector<Eigen::MatrixXd>& genotypes) const;
  std::vector<Eigen::MatrixXd> Split(const Eigen::VectorXd& candidate) const;

  Direction direction_;
  evolve_internal::Rng rng_;
  StudyGaSettings settings_;
  std::vector<Pool> populations_;
  std::vector<std::vector<Eigen::MatrixXd>> starts_;  ///< until the first Tell()
  Eigen::VectorXd box_lower_, box_upper_;             ///< Rastrigin form: where starts are drawn
  Eigen::Index total_size_ = 0;
  int generation_ = 0;
  std::vector<Eigen::VectorXd> pending_;  ///< asked, not yet told
  Eigen::VectorXd best_;
  double best_fitness_;
  std::int64_t evaluations_ = 0;
};

}  // namespace hexapod
