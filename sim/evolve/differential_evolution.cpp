// Differential evolution, DE/rand/1/bin (Storn & Price 1997), with greedy one-to-one selection.
//
// Settings: F = 0.5, CR = 0.9. Population default clamp(10·dims, 20, 200): the classic 10·dims
// rule, at least 20 so that tiny problems keep enough diversity to escape local minima, at most
// 200 so that high-dimensional genotypes (an LCNN has hundreds of weights) still make progress
// per evaluation. The box only seeds the initial population; trials are not clipped.

#include <algorithm>
#include <stdexcept>

#include "sim/evolve/optimizer_internal.hpp"

namespace hexapod::evolve_internal {
namespace {

class DifferentialEvolution : public Optimizer {
 public:
  static constexpr double kF = 0.5;
  static constexpr double kCr = 0.9;

  DifferentialEvolution(const Problem& problem, std::uint64_t seed, int population)
      : problem_(problem),
        rng_(seed),
        size_(population == 0 ? std::clamp(10 * problem.dims, 20, 200) : population),
        best_fitness_(WorstFitness(problem.direction)) {
    if (size_ < 4) throw std::invalid_argument("de: population must be >= 4");
  }

  std::vector<Eigen::VectorXd> Ask() override {
    if (!pending_.empty()) throw std::logic_error("de: Ask() twice without Tell()");
    if (members_.empty()) {
      for (int i = 0; i < size_; ++i) {
        pending_.push_back(rng_.UniformInBox(problem_.lower, problem_.upper));
      }
      return pending_;
    }
    const Eigen::Index dims = problem_.dims;
    for (int target = 0; target < size_; ++target) {
      // Three distinct members, all different from the target.
      int r1, r2, r3;
      do r1 = rng_.UniformInt(0, size_ - 1);
      while (r1 == target);
      do r2 = rng_.UniformInt(0, size_ - 1);
      while (r2 == target || r2 == r1);
      do r3 = rng_.UniformInt(0, size_ - 1);
      while (r3 == target || r3 == r1 || r3 == r2);
      // At least one coordinate comes from the mutant, or the trial would equal the target.
      const auto forced = static_cast<Eigen::Index>(rng_.UniformInt(0, problem_.dims - 1));
      Eigen::VectorXd trial = members_[target];
      for (Eigen::Index j = 0; j < dims; ++j) {
        if (j == forced || rng_.Uniform() < kCr) {
          trial[j] = members_[r1][j] + kF * (members_[r2][j] - members_[r3][j]);
        }
      }
      pending_.push_back(std::move(trial));
    }
    return pending_;
  }

  void Tell(const std::vector<double>& fitness) override {
    if (pending_.empty()) throw std::logic_error("de: Tell() without Ask()");
    if (fitness.size() != pending_.size()) {
      throw std::invalid_argument("de: Tell() needs one fitness per asked candidate");
    }
    const bool initial = members_.empty();
    for (std::size_t i = 0; i < fitness.size(); ++i) {
      ++evaluations_;
      const double score = Score(problem_.direction, fitness[i]);
      if (best_.size() == 0 || score > Score(problem_.direction, best_fitness_)) {
        best_ = pending_[i];
        best_fitness_ = fitness[i];
      }
      if (initial) {
        members_.push_back(pending_[i]);
        fitnesses_.push_back(fitness[i]);
      } else if (score >= Score(problem_.direction, fitnesses_[i])) {
        // ">=" lets the population drift across plateaus.
        members_[i] = pending_[i];
        fitnesses_[i] = fitness[i];
      }
    }
    pending_.clear();
  }

  const Eigen::VectorXd& Best() const override { return best_; }
  double BestFitness() const override { return best_fitness_; }
  std::int64_t Evaluations() const override { return evaluations_; }
  std::string Name() const override { return "de"; }

  OptimizerState SaveState() const override {
    if (!pending_.empty()) throw std::logic_error("de: SaveState() between Ask() and Tell()");
    OptimizerState state;
    state.kind = Name();
    rng_.Save(state);
    StateWriter w(state);
    w.Put("members", members_, problem_.dims);
    w.Put("fitness", fitnesses_);
    w.Put("best", best_);
    w.Put("best_fitness", best_fitness_);
    w.Put("evaluations", static_cast<double>(evaluations_));
    return state;
  }

  void RestoreState(const OptimizerState& state) override {
    if (!pending_.empty()) throw std::logic_error("de: RestoreState() between Ask() and Tell()");
    ExpectKind(state, Name());
    const StateReader r(state);
    auto members = r.List("members", problem_.dims);
    auto fitness = r.Raw("fitness");
    if (fitness.size() != members.size() ||
        (!members.empty() && members.size() != static_cast<std::size_t>(size_))) {
      StateReader::Fail("the population does not fit (size " + std::to_string(size_) + ")");
    }
    const Eigen::MatrixXd best = r.Matrix("best", -1, -1);
    if (best.size() != 0 && best.size() != problem_.dims)
      StateReader::Fail("'best' has the wrong size");
    const double best_fitness = r.Scalar("best_fitness");
    const auto evaluations = r.Integer("evaluations");
    Rng rng = rng_;
    rng.Restore(state);
    members_ = std::move(members);
    fitnesses_ = std::move(fitness);
    best_ = Eigen::Map<const Eigen::VectorXd>(best.data(), best.size());
    best_fitness_ = best_fitness;
    evaluations_ = evaluations;
    rng_ = rng;
  }

 private:
  Problem problem_;
  Rng rng_;
  int size_;
  std::vector<Eigen::VectorXd> members_;
  std::vector<double> fitnesses_;
  std::vector<Eigen::VectorXd> pending_;
  Eigen::VectorXd best_;
  double best_fitness_;
  std::int64_t evaluations_ = 0;
};

}  // namespace

std::unique_ptr<Optimizer> MakeDifferentialEvolution(const OptimizerConfig& config,
                                                     const Problem& problem) {
  return std::make_unique<DifferentialEvolution>(problem, config.seed, config.population);
}

}  // namespace hexapod::evolve_internal
