// The study's GA (SPEC §7.1).

#include "sim/evolve/study_ga.hpp"

#include <stdexcept>

namespace hexapod {

using evolve_internal::Score;

StudyGa::StudyGa(const Problem& problem, std::uint64_t seed, int max_size)
    : problem_(problem),
      rng_(seed),
      max_size_(max_size == 0 ? kDefaultMaxSize : max_size),
      best_fitness_(evolve_internal::WorstFitness(problem.direction)) {
  if (max_size_ < 2) throw std::invalid_argument("study-ga: population must be >= 2");
}

int StudyGa::FittestIndex() const {
  int best = 0;  // ties keep the earliest member
  for (int i = 1; i < static_cast<int>(fitnesses_.size()); ++i) {
    if (Score(problem_.direction, fitnesses_[i]) > Score(problem_.direction, fitnesses_[best])) {
      best = i;
    }
  }
  return best;
}

int StudyGa::WeakestIndex() const {
  int worst = 0;  // ties pick the earliest member
  for (int i = 1; i < static_cast<int>(fitnesses_.size()); ++i) {
    if (Score(problem_.direction, fitnesses_[i]) < Score(problem_.direction, fitnesses_[worst])) {
      worst = i;
    }
  }
  return worst;
}

std::vector<Eigen::VectorXd> StudyGa::Ask() {
  if (!pending_.empty()) throw std::logic_error("study-ga: Ask() twice without Tell()");
  if (members_.empty()) {
    pending_ = {rng_.UniformInBox(problem_.lower, problem_.upper),
                rng_.UniformInBox(problem_.lower, problem_.upper)};
    return pending_;
  }
  ++generation_;
  const int first = FittestIndex();
  // A uniformly random member other than the fittest.
  int second = rng_.UniformInt(0, static_cast<int>(members_.size()) - 2);
  if (second >= first) ++second;
  const Eigen::VectorXd& a = members_[first];
  const Eigen::VectorXd& b = members_[second];
  const double scale = 1.0 / (0.1 * static_cast<double>(generation_));
  Eigen::VectorXd child(a.size());
  for (Eigen::Index i = 0; i < child.size(); ++i) {
    const double m = rng_.Uniform();
    child[i] = m * a[i] + (1.0 - m) * b[i];
    if (rng_.Uniform() < 0.1) {
      const double sign_size = rng_.Uniform(-1.0, 1.0);  // a: the ± and the magnitude
      const int r = rng_.UniformInt(1, 5);
      child[i] += sign_size * static_cast<double>(r) * scale;
    }
  }
  pending_ = {child};
  return pending_;
}

void StudyGa::Consider(const Eigen::VectorXd& x, double fitness) {
  ++evaluations_;
  if (best_.size() == 0 ||
      Score(problem_.direction, fitness) > Score(problem_.direction, best_fitness_)) {
    best_ = x;
    best_fitness_ = fitness;
  }
}

void StudyGa::Tell(const std::vector<double>& fitness) {
  if (pending_.empty()) throw std::logic_error("study-ga: Tell() without Ask()");
  if (fitness.size() != pending_.size()) {
    throw std::invalid_argument("study-ga: Tell() needs one fitness per asked candidate");
  }
  for (std::size_t i = 0; i < fitness.size(); ++i) {
    Consider(pending_[i], fitness[i]);
    if (static_cast<int>(members_.size()) < max_size_) {
      members_.push_back(pending_[i]);
      fitnesses_.push_back(fitness[i]);
      continue;
    }
    const int weakest = WeakestIndex();
    if (Score(problem_.direction, fitness[i]) > Score(problem_.direction, fitnesses_[weakest])) {
      members_[weakest] = pending_[i];
      fitnesses_[weakest] = fitness[i];
    }
  }
  pending_.clear();
}

namespace evolve_internal {

std::unique_ptr<Optimizer> MakeStudyGa(const OptimizerConfig& config, const Problem& problem) {
  return std::make_unique<StudyGa>(problem, config.seed, config.population);
}

}  // namespace evolve_internal
}  // namespace hexapod
