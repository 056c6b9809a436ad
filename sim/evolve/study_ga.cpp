// The study's GA (SPEC §7.1).

#include "sim/evolve/study_ga.hpp"

#include <stdexcept>

namespace hexapod {

using evolve_internal::Score;

std::string_view CrossoverName(Crossover crossover) {
  switch (crossover) {
    case Crossover::kBlend:
      return "blend";
    case Crossover::kMean:
      return "mean";
    case Crossover::kColumn:
      return "column";
    case Crossover::kRow:
      return "row";
    case Crossover::kAny:
      return "any";
  }
  return "?";
}

Crossover ParseCrossover(std::string_view name) {
  for (Crossover c : {Crossover::kBlend, Crossover::kMean, Crossover::kColumn, Crossover::kRow,
                      Crossover::kAny}) {
    if (CrossoverName(c) == name) return c;
  }
  throw std::invalid_argument("unknown crossover '" + std::string(name) +
                              "' (known: blend, mean, column, row, any)");
}

void StudyGaSettings::Validate() const {
  if (max_size < 2) throw std::invalid_argument("study-ga: population must be >= 2");
  if (!(mutation_probability >= 0.0 && mutation_probability <= 1.0)) {
    throw std::invalid_argument("study-ga: mutation_probability must be in [0, 1]");
  }
  if (freeze_at && !std::isfinite(*freeze_at)) {
    throw std::invalid_argument("study-ga: freeze_at must be finite");
  }
}

StudyGa::StudyGa(const Problem& problem, std::uint64_t seed, int max_size)
    : direction_(problem.direction),
      rng_(seed),
      best_fitness_(evolve_internal::WorstFitness(problem.direction)) {
  settings_.max_size = max_size == 0 ? kDefaultMaxSize : max_size;
  settings_.Validate();
  // The two random starting genotypes are drawn by the first Ask(), as the study did.
  populations_.resize(1);
  populations_[0].rows = problem.dims;
  populations_[0].cols = 1;
  total_size_ = problem.dims;
  box_lower_ = problem.lower;
  box_upper_ = problem.upper;
}

StudyGa::StudyGa(std::vector<std::vector<Eigen::MatrixXd>> starts, Direction direction,
                 std::uint64_t seed, const StudyGaSettings& settings)
    : direction_(direction),
      rng_(seed),
      settings_(settings),
      starts_(std::move(starts)),
      best_fitness_(evolve_internal::WorstFitness(direction)) {
  settings_.Validate();
  if (starts_.empty()) throw std::invalid_argument("study-ga: no populations");
  const std::size_t count = starts_[0].size();
  if (count < 2) throw std::invalid_argument("study-ga: each population needs >= 2 genotypes");
  for (const auto& start : starts_) {
    if (start.size() != count) {
      throw std::invalid_argument("study-ga: every population needs as many starting genotypes");
    }
    Pool pop;
    pop.rows = start[0].rows();
    pop.cols = start[0].cols();
    if (pop.rows < 1 || pop.cols < 1) throw std::invalid_argument("study-ga: empty genotype");
    for (const auto& g : start) {
      if (g.rows() != pop.rows || g.cols() != pop.cols || !g.allFinite()) {
        throw std::invalid_argument(
            "study-ga: a population's starting genotypes must share one shape and be finite");
      }
    }
    total_size_ += pop.rows * pop.cols;
    populations_.push_back(std::move(pop));
  }
}

int StudyGa::FittestIndex(const Pool& pop) const {
  int best = 0;  // ties keep the earliest member
  for (int i = 1; i < static_cast<int>(pop.fitness.size()); ++i) {
    if (Score(direction_, pop.fitness[i]) > Score(direction_, pop.fitness[best])) best = i;
  }
  return best;
}

int StudyGa::WeakestIndex(const Pool& pop) const {
  int worst = 0;  // ties pick the earliest member
  for (int i = 1; i < static_cast<int>(pop.fitness.size()); ++i) {
    if (Score(direction_, pop.fitness[i]) < Score(direction_, pop.fitness[worst])) worst = i;
  }
  return worst;
}

const Eigen::MatrixXd& StudyGa::Fittest(int p) const {
  const Pool& pop = populations_.at(static_cast<std::size_t>(p));
  if (pop.members.empty()) throw std::logic_error("study-ga: no members before the first Tell()");
  return pop.members[static_cast<std::size_t>(FittestIndex(pop))];
}

double StudyGa::FittestFitness(int p) const {
  const Pool& pop = populations_.at(static_cast<std::size_t>(p));
  if (pop.members.empty()) throw std::logic_error("study-ga: no members before the first Tell()");
  return pop.fitness[static_cast<std::size_t>(FittestIndex(pop))];
}

std::vector<Eigen::VectorXd> StudyGa::Population() const {
  std::vector<Eigen::VectorXd> flat;
  for (const auto& m : populations_[0].members) {
    flat.push_back(Eigen::Map<const Eigen::VectorXd>(m.data(), m.size()));
  }
  return flat;
}

Eigen::VectorXd StudyGa::Concatenate(const std::vector<Eigen::MatrixXd>& genotypes) const {
  Eigen::VectorXd x(total_size_);
  Eigen::Index at = 0;
  for (const auto& g : genotypes) {
    x.segment(at, g.size()) = Eigen::Map<const Eigen::VectorXd>(g.data(), g.size());
    at += g.size();
  }
  return x;
}

std::vector<Eigen::MatrixXd> StudyGa::Split(const Eigen::VectorXd& candidate) const {
  std::vector<Eigen::MatrixXd> genotypes;
  Eigen::Index at = 0;
  for (const auto& pop : populations_) {
    genotypes.push_back(
        Eigen::Map<const Eigen::MatrixXd>(candidate.data() + at, pop.rows, pop.cols));
    at += pop.rows * pop.cols;
  }
  return genotypes;
}

Eigen::MatrixXd StudyGa::MakeChild(const Pool& pop) {
  const int first = FittestIndex(pop);
  if (pop.frozen) return pop.members[static_cast<std::size_t>(first)];
  // A uniformly random member other than the fittest.
  int second = rng_.UniformInt(0, static_cast<int>(pop.members.size()) - 2);
  if (second >= first) ++second;
  const Eigen::MatrixXd& a = pop.members[static_cast<std::size_t>(first)];
  const Eigen::MatrixXd& b = pop.members[static_cast<std::size_t>(second)];

  Crossover kind = settings_.crossover;
  if (kind == Crossover::kAny) {
    constexpr Crossover kKinds[] = {Crossover::kBlend, Crossover::kColumn, Crossover::kRow};
    kind = kKinds[rng_.UniformInt(0, 2)];
  }
  // The single cut point; with one column (row) a cut inside is impossible and the child is A.
  Eigen::Index cut = 0;
  if (kind == Crossover::kColumn) {
    cut = pop.cols >= 2 ? rng_.UniformInt(1, static_cast<int>(pop.cols) - 1) : pop.cols;
  } else if (kind == Crossover::kRow) {
    cut = pop.rows >= 2 ? rng_.UniformInt(1, static_cast<int>(pop.rows) - 1) : pop.rows;
  }

  const double scale = 1.0 / (0.1 * static_cast<double>(generation_));
  Eigen::MatrixXd child(pop.rows, pop.cols);
  // One pass in column-major order: for blend, m and the mutation draws interleave per weight
  // (the Rastrigin figures in docs/evolution.md depend on this order).
  for (Eigen::Index i = 0; i < child.size(); ++i) {
    const Eigen::Index row = i % pop.rows, col = i / pop.rows;
    double c = 0.0;
    switch (kind) {
      case Crossover::kBlend: {
        const double m = rng_.Uniform();
        c = m * a.data()[i] + (1.0 - m) * b.data()[i];
        break;
      }
      case Crossover::kMean:
        c = 0.5 * (a.data()[i] + b.data()[i]);
        break;
      case Crossover::kColumn:
        c = col < cut ? a.data()[i] : b.data()[i];
        break;
      case Crossover::kRow:
      case Crossover::kAny:
        c = row < cut ? a.data()[i] : b.data()[i];
        break;
    }
    if (rng_.Uniform() < settings_.mutation_probability) {
      double factor = 0.0;  // a: the ± and the magnitude
      if (settings_.mutation == MutationDraw::kSymmetric) {
        factor = rng_.Uniform(-1.0, 1.0);
      } else {
        factor = rng_.Uniform(0.1, 1.0);
        if (rng_.Uniform() < 0.5) factor = -factor;
      }
      const int r = rng_.UniformInt(1, 5);
      c += factor * static_cast<double>(r) * scale;
    }
    child.data()[i] = c;
  }
  return child;
}

std::vector<Eigen::VectorXd> StudyGa::Ask() {
  if (!pending_.empty()) throw std::logic_error("study-ga: Ask() twice without Tell()");
  if (populations_[0].members.empty()) {
    if (starts_.empty()) {
      pending_ = {rng_.UniformInBox(box_lower_, box_upper_),
                  rng_.UniformInBox(box_lower_, box_upper_)};
    } else {
      for (std::size_t k = 0; k < starts_[0].size(); ++k) {
        std::vector<Eigen::MatrixXd> genotypes;
        for (const auto& start : starts_) genotypes.push_back(start[k]);
        pending_.push_back(Concatenate(genotypes));
      }
    }
    return pending_;
  }
  ++generation_;
  std::vector<Eigen::MatrixXd> children;
  for (const auto& pop : populations_) children.push_back(MakeChild(pop));
  pending_ = {Concatenate(children)};
  return pending_;
}

void StudyGa::Join(Pool& pop, const Eigen::MatrixXd& genotype, double fitness) {
  if (pop.frozen) return;
  if (static_cast<int>(pop.members.size()) < settings_.max_size) {
    pop.members.push_back(genotype);
    pop.fitness.push_back(fitness);
  } else {
    const auto weakest = static_cast<std::size_t>(WeakestIndex(pop));
    if (Score(direction_, fitness) > Score(direction_, pop.fitness[weakest])) {
      pop.members[weakest] = genotype;
      pop.fitness[weakest] = fitness;
    }
  }
}

void StudyGa::TellPerPopulation(const std::vector<double>& global,
                                const std::vector<std::vector<double>>& per_population) {
  if (pending_.empty()) throw std::logic_error("study-ga: Tell() without Ask()");
  if (global.size() != pending_.size() || per_population.size() != pending_.size()) {
    throw std::invalid_argument("study-ga: Tell() needs one fitness per asked candidate");
  }
  for (const auto& f : per_population) {
    if (f.size() != populations_.size()) {
      throw std::invalid_argument("study-ga: Tell() needs one fitness per population");
    }
  }
  for (std::size_t k = 0; k < pending_.size(); ++k) {
    ++evaluations_;
    if (best_.size() == 0 || Score(direction_, global[k]) > Score(direction_, best_fitness_)) {
      best_ = pending_[k];
      best_fitness_ = global[k];
    }
    const std::vector<Eigen::MatrixXd> genotypes = Split(pending_[k]);
    for (std::size_t p = 0; p < populations_.size(); ++p) {
      Join(populations_[p], genotypes[p], per_population[k][p]);
    }
  }
  // A population whose fittest member reached the target is evolved: frozen from now on.
  if (settings_.freeze_at) {
    for (auto& pop : populations_) {
      const double f = pop.fitness[static_cast<std::size_t>(FittestIndex(pop))];
      if (Score(direction_, f) >= Score(direction_, *settings_.freeze_at)) pop.frozen = true;
    }
  }
  starts_.clear();
  pending_.clear();
}

void StudyGa::Tell(const std::vector<double>& fitness) {
  if (pending_.empty()) throw std::logic_error("study-ga: Tell() without Ask()");
  if (fitness.size() != pending_.size()) {
    throw std::invalid_argument("study-ga: Tell() needs one fitness per asked candidate");
  }
  std::vector<std::vector<double>> per_population;
  for (double f : fitness) per_population.emplace_back(populations_.size(), f);
  TellPerPopulation(fitness, per_population);
}

OptimizerState StudyGa::SaveState() const {
  if (!pending_.empty()) throw std::logic_error("study-ga: SaveState() between Ask() and Tell()");
  OptimizerState state;
  state.kind = Name();
  rng_.Save(state);
  evolve_internal::StateWriter w(state);
  w.Put("generation", static_cast<double>(generation_));
  w.Put("evaluations", static_cast<double>(evaluations_));
  w.Put("best_fitness", best_fitness_);
  w.Put("best", best_);
  w.Put("populations", static_cast<double>(populations_.size()));
  for (std::size_t p = 0; p < populations_.size(); ++p) {
    const Pool& pop = populations_[p];
    const std::string key = "population" + std::to_string(p);
    std::vector<Eigen::VectorXd> flat;
    for (const auto& m : pop.members)
      flat.emplace_back(Eigen::Map<const Eigen::VectorXd>(m.data(), m.size()));
    w.Put(key + ".members", flat, pop.rows * pop.cols);
    w.Put(key + ".fitness", pop.fitness);
    w.Put(key + ".frozen", pop.frozen ? 1.0 : 0.0);
  }
  return state;
}

void StudyGa::RestoreState(const OptimizerState& state) {
  if (!pending_.empty())
    throw std::logic_error("study-ga: RestoreState() between Ask() and Tell()");
  evolve_internal::ExpectKind(state, Name());
  const evolve_internal::StateReader r(state);
  if (r.Integer("populations") != static_cast<std::int64_t>(populations_.size())) {
    r.Fail("population count does not match");
  }
  // Read everything first, so that a bad state leaves this optimiser unchanged.
  std::vector<Pool> pops = populations_;
  for (std::size_t p = 0; p < pops.size(); ++p) {
    Pool& pop = pops[p];
    const std::string key = "population" + std::to_string(p);
    pop.members.clear();
    for (const auto& v : r.List(key + ".members", pop.rows * pop.cols)) {
      pop.members.emplace_back(Eigen::Map<const Eigen::MatrixXd>(v.data(), pop.rows, pop.cols));
    }
    pop.fitness = r.Raw(key + ".fitness");
    if (pop.fitness.size() != pop.members.size() || pop.members.size() == 1 ||
        static_cast<int>(pop.members.size()) > settings_.max_size) {
      r.Fail(key + ": members and fitnesses do not fit");
    }
    pop.frozen = r.Scalar(key + ".frozen") != 0.0;
  }
  const double best_fitness = r.Scalar("best_fitness");
  const Eigen::MatrixXd best_matrix = r.Matrix("best", -1, -1);
  const Eigen::VectorXd best =
      Eigen::Map<const Eigen::VectorXd>(best_matrix.data(), best_matrix.size());
  if (best.size() != 0 && best.size() != total_size_) r.Fail("'best' has the wrong size");
  const auto generation = r.Integer("generation");
  const auto evaluations = r.Integer("evaluations");
  evolve_internal::Rng rng = rng_;
  rng.Restore(state);

  populations_ = std::move(pops);
  best_fitness_ = best_fitness;
  best_ = best;
  generation_ = static_cast<int>(generation);
  evaluations_ = evaluations;
  rng_ = rng;
  if (!populations_[0].members.empty()) starts_.clear();  // else the first Ask() still needs them
}

namespace evolve_internal {

std::unique_ptr<Optimizer> MakeStudyGa(const OptimizerConfig& config, const Problem& problem) {
  return std::make_unique<StudyGa>(problem, config.seed, config.population);
}

}  // namespace evolve_internal
}  // namespace hexapod
