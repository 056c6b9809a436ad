// CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", 2016): (μ/μ_w, λ) recombination,
// cumulative step-size adaptation, rank-one + rank-μ covariance update, with IPOP restarts
// (Auger & Hansen 2005): λ doubles on every restart.
//
// The first run starts at the box centre with σ0 = 0.3 · mean(upper − lower); restarts start at a
// uniform random point of the box (so they explore other basins) with the same σ0. A restart is
// triggered by stagnation (best-of-generation fitness range over the last 10 + ⌈30n/λ⌉
// generations, and within the last one, below 1e-10), σ collapse (σ·√max(C_ii) < 1e-12·σ0) or
// cond(C) > 1e14. λ defaults to 4 + ⌊3 ln n⌋; config.population sets the first run's λ.
//
// Above kFullCovarianceMaxDims dimensions (an LCNN genotype of all 18 joints has 12,384) a full
// covariance no longer fits (n² doubles) nor decomposes (n³), and the strategy becomes
// sep-CMA-ES (Ros & Hansen 2008): C is diagonal, its learning rates c1 and cμ are multiplied by
// (n + 2)/3, sampling is y = √diag(C) ⊙ z.

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <stdexcept>

#include "sim/evolve/optimizer_internal.hpp"

namespace hexapod::evolve_internal {
namespace {

constexpr int kFullCovarianceMaxDims = 1000;

class CmaEs : public Optimizer {
 public:
  CmaEs(const Problem& problem, std::uint64_t seed, int population)
      : problem_(problem),
        rng_(seed),
        n_(problem.dims),
        separable_(problem.dims > kFullCovarianceMaxDims),
        sigma0_(0.3 * (problem.upper - problem.lower).mean()),
        best_fitness_(WorstFitness(problem.direction)) {
    const double n = static_cast<double>(n_);
    lambda_ = population == 0 ? 4 + static_cast<int>(std::floor(3.0 * std::log(n))) : population;
    if (lambda_ < 2) throw std::invalid_argument("cmaes: population must be >= 2");
    // A degenerate box would give σ0 = 0; fall back to a unit step.
    if (!(sigma0_ > 0.0)) sigma0_ = 1.0;
    chi_n_ = std::sqrt(n) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
    Start(0.5 * (problem.lower + problem.upper));
  }

  std::vector<Eigen::VectorXd> Ask() override {
    if (!pending_.empty()) throw std::logic_error("cmaes: Ask() twice without Tell()");
    steps_.resize(lambda_);
    for (int k = 0; k < lambda_; ++k) {
      Eigen::VectorXd z(n_);
      for (int i = 0; i < n_; ++i) z[i] = rng_.Normal();
      // y = B·D·z ~ N(0, C); separable: B = I.
      steps_[k] = separable_ ? Eigen::VectorXd(scales_.array() * z.array())
                             : Eigen::VectorXd(basis_ * (scales_.array() * z.array()).matrix());
      pending_.push_back(mean_ + sigma_ * steps_[k]);
    }
    return pending_;
  }

  void Tell(const std::vector<double>& fitness) override {
    if (pending_.empty()) throw std::logic_error("cmaes: Tell() without Ask()");
    if (fitness.size() != pending_.size()) {
      throw std::invalid_argument("cmaes: Tell() needs one fitness per asked candidate");
    }
    std::vector<double> scores(fitness.size());
    for (std::size_t k = 0; k < fitness.size(); ++k) {
      ++evaluations_;
      scores[k] = Score(problem_.direction, fitness[k]);
      if (best_.size() == 0 || scores[k] > Score(problem_.direction, best_fitness_)) {
        best_ = pending_[k];
        best_fitness_ = fitness[k];
      }
    }
    std::vector<int> order(fitness.size());
    std::iota(order.begin(), order.end(), 0);
    // Stable, so equal scores rank by index and runs stay deterministic.
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return scores[a] > scores[b]; });
    Update(order);
    pending_.clear();

    history_.push_back(scores[order[0]]);
    const auto horizon = static_cast<std::size_t>(
        10 + std::ceil(30.0 * static_cast<double>(n_) / static_cast<double>(lambda_)));
    while (history_.size() > horizon) history_.pop_front();
    if (ShouldRestart(horizon, scores[order.front()] - scores[order.back()])) {
      lambda_ *= 2;
      Start(rng_.UniformInBox(problem_.lower, problem_.upper));
    }
  }

  const Eigen::VectorXd& Best() const override { return best_; }
  double BestFitness() const override { return best_fitness_; }
  std::int64_t Evaluations() const override { return evaluations_; }
  std::string Name() const override { return "cmaes"; }

  OptimizerState SaveState() const override {
    if (!pending_.empty()) throw std::logic_error("cmaes: SaveState() between Ask() and Tell()");
    OptimizerState state;
    state.kind = Name();
    rng_.Save(state);
    StateWriter w(state);
    w.Put("lambda", static_cast<double>(lambda_));
    w.Put("mean", mean_);
    w.Put("sigma", sigma_);
    w.Put("cov", cov_);
    w.Put("basis", basis_);
    w.Put("scales", scales_);
    w.Put("ps", ps_);
    w.Put("pc", pc_);
    w.Put("eigen_range", std::vector<double>{min_eigen_, max_eigen_});
    w.Put("generation", static_cast<double>(generation_));
    w.Put("eigen_generation", static_cast<double>(eigen_generation_));
    w.Put("history", history_);
    w.Put("best", best_);
    w.Put("best_fitness", best_fitness_);
    w.Put("evaluations", static_cast<double>(evaluations_));
    return state;
  }

  void RestoreState(const OptimizerState& state) override {
    if (!pending_.empty()) throw std::logic_error("cmaes: RestoreState() between Ask() and Tell()");
    ExpectKind(state, Name());
    const StateReader r(state);
    const auto lambda = r.Integer("lambda");
    if (lambda < 2 || lambda > 100'000'000) StateReader::Fail("'lambda' out of range");
    const Eigen::Index cov_cols = separable_ ? 1 : n_;
    Eigen::MatrixXd cov = r.Matrix("cov", n_, cov_cols);
    Eigen::MatrixXd basis = r.Matrix("basis", separable_ ? 0 : n_, separable_ ? 0 : n_);
    Eigen::VectorXd mean = r.Vector("mean", n_), scales = r.Vector("scales", n_);
    Eigen::VectorXd ps = r.Vector("ps", n_), pc = r.Vector("pc", n_);
    const auto& range = r.Raw("eigen_range");
    if (range.size() != 2) StateReader::Fail("'eigen_range' must be two numbers");
    const Eigen::MatrixXd best = r.Matrix("best", -1, -1);
    if (best.size() != 0 && best.size() != n_) StateReader::Fail("'best' has the wrong size");
    const auto& history = r.Raw("history");
    const double sigma = r.Scalar("sigma"), best_fitness = r.Scalar("best_fitness");
    const auto generation = r.Integer("generation"),
               eigen_generation = r.Integer("eigen_generation");
    const auto evaluations = r.Integer("evaluations");
    Rng rng = rng_;
    rng.Restore(state);

    lambda_ = static_cast<int>(lambda);
    SetParameters();
    mean_ = std::move(mean);
    sigma_ = sigma;
    cov_ = std::move(cov);
    basis_ = std::move(basis);
    scales_ = std::move(scales);
    ps_ = std::move(ps);
    pc_ = std::move(pc);
    min_eigen_ = range[0];
    max_eigen_ = range[1];
    generation_ = generation;
    eigen_generation_ = eigen_generation;
    history_.assign(history.begin(), history.end());
    best_ = Eigen::Map<const Eigen::VectorXd>(best.data(), best.size());
    best_fitness_ = best_fitness;
    evaluations_ = evaluations;
    rng_ = rng;
  }

 private:
  /// Strategy parameters for the current λ (Hansen's defaults).
  void SetParameters() {
    const double n = static_cast<double>(n_);
    mu_ = lambda_ / 2;
    weights_.resize(mu_);
    for (int i = 0; i < mu_; ++i) {
      weights_[i] = std::log(static_cast<double>(mu_) + 0.5) - std::log(static_cast<double>(i + 1));
    }
    weights_ /= weights_.sum();
    mu_eff_ = 1.0 / weights_.squaredNorm();
    cc_ = (4.0 + mu_eff_ / n) / (n + 4.0 + 2.0 * mu_eff_ / n);
    cs_ = (mu_eff_ + 2.0) / (n + mu_eff_ + 5.0);
    c1_ = 2.0 / ((n + 1.3) * (n + 1.3) + mu_eff_);
    cmu_ = std::min(1.0 - c1_,
                    2.0 * (mu_eff_ - 2.0 + 1.0 / mu_eff_) / ((n + 2.0) * (n + 2.0) + mu_eff_));
    damps_ = 1.0 + 2.0 * std::max(0.0, std::sqrt((mu_eff_ - 1.0) / (n + 1.0)) - 1.0) + cs_;
    if (separable_) {
      // A diagonal C can learn (n + 2)/3 times faster (Ros & Hansen 2008).
      c1_ = std::min(1.0, c1_ * (n + 2.0) / 3.0);
      cmu_ = std::min(1.0 - c1_, cmu_ * (n + 2.0) / 3.0);
    }
  }

  /// (Re)starts the strategy at `mean` with the current λ.
  void Start(const Eigen::VectorXd& mean) {
    SetParameters();
    mean_ = mean;
    sigma_ = sigma0_;
    if (separable_) {
      cov_ = Eigen::VectorXd::Ones(n_);  // the diagonal, as one column
      basis_.resize(0, 0);
    } else {
      cov_ = Eigen::MatrixXd::Identity(n_, n_);
      basis_ = Eigen::MatrixXd::Identity(n_, n_);
    }
    scales_ = Eigen::VectorXd::Ones(n_);
    ps_ = Eigen::VectorXd::Zero(n_);
    pc_ = Eigen::VectorXd::Zero(n_);
    min_eigen_ = max_eigen_ = 1.0;
    generation_ = 0;
    eigen_generation_ = 0;
    history_.clear();
  }

  void Update(const std::vector<int>& order) {
    ++generation_;
    Eigen::VectorXd y_w = Eigen::VectorXd::Zero(n_);
    for (int i = 0; i < mu_; ++i) y_w += weights_[i] * steps_[order[i]];
    mean_ += sigma_ * y_w;

    // C^(-1/2)·y_w = B·D^(-1)·Bᵀ·y_w.
    const Eigen::VectorXd whitened =
        separable_ ? Eigen::VectorXd(y_w.cwiseQuotient(scales_))
                   : Eigen::VectorXd(basis_ * (basis_.transpose() * y_w).cwiseQuotient(scales_));
    ps_ = (1.0 - cs_) * ps_ + std::sqrt(cs_ * (2.0 - cs_) * mu_eff_) * whitened;
    const double ps_norm = ps_.norm();
    const double decay = 1.0 - std::pow(1.0 - cs_, 2.0 * static_cast<double>(generation_));
    const bool hsig =
        ps_norm / std::sqrt(decay) / chi_n_ < 1.4 + 2.0 / (static_cast<double>(n_) + 1.0);
    pc_ = (1.0 - cc_) * pc_ + (hsig ? std::sqrt(cc_ * (2.0 - cc_) * mu_eff_) : 0.0) * y_w;

    // Without hsig the rank-one term misses variance; (1 − hsig)·cc(2 − cc) puts it back.
    const double lost = hsig ? 0.0 : cc_ * (2.0 - cc_);
    if (separable_) {
      Eigen::VectorXd rank_mu = Eigen::VectorXd::Zero(n_);
      for (int i = 0; i < mu_; ++i) rank_mu += weights_[i] * steps_[order[i]].cwiseAbs2();
      cov_ = (1.0 - c1_ - cmu_ + c1_ * lost) * cov_ + c1_ * pc_.cwiseAbs2() + cmu_ * rank_mu;
      sigma_ *= std::exp((cs_ / damps_) * (ps_norm / chi_n_ - 1.0));
      Decompose();  // O(n): every generation
      return;
    }
    Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n_, n_);
    for (int i = 0; i < mu_; ++i) {
      const Eigen::VectorXd& y = steps_[order[i]];
      rank_mu.noalias() += weights_[i] * y * y.transpose();
    }
    cov_ = (1.0 - c1_ - cmu_ + c1_ * lost) * cov_ + c1_ * pc_ * pc_.transpose() + cmu_ * rank_mu;
    sigma_ *= std::exp((cs_ / damps_) * (ps_norm / chi_n_ - 1.0));

    // Decompose lazily: O(n³) work every ~1/(10·n·(c1 + cμ)) generations keeps O(n²) per sample.
    const double gap =
        static_cast<double>(lambda_) / ((c1_ + cmu_) * static_cast<double>(n_) * 10.0);
    if (static_cast<double>(generation_ - eigen_generation_) >= gap) Decompose();
  }

  void Decompose() {
    eigen_generation_ = generation_;
    if (separable_) {
      min_eigen_ = cov_.minCoeff();
      max_eigen_ = cov_.maxCoeff();
      scales_ = cov_.col(0).cwiseMax(1e-300).cwiseSqrt();
      return;
    }
    cov_ = 0.5 * (cov_ + cov_.transpose());  // keep exact symmetry against round-off
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(cov_);
    basis_ = solver.eigenvectors();
    const Eigen::VectorXd eigenvalues = solver.eigenvalues();
    min_eigen_ = eigenvalues.minCoeff();
    max_eigen_ = eigenvalues.maxCoeff();
    // Negative eigenvalues are round-off; the condition test below restarts on them.
    scales_ = eigenvalues.cwiseMax(1e-300).cwiseSqrt();
  }

  bool ShouldRestart(std::size_t horizon, double generation_range) const {
    if (!mean_.allFinite() || !std::isfinite(sigma_)) return true;
    const double max_variance = separable_ ? cov_.maxCoeff() : cov_.diagonal().maxCoeff();
    if (sigma_ * std::sqrt(max_variance) < 1e-12 * sigma0_) return true;
    if (!(min_eigen_ > 0.0) || max_eigen_ > 1e14 * min_eigen_) return true;
    if (history_.size() >= horizon) {
      const auto [lo, hi] = std::minmax_element(history_.begin(), history_.end());
      if (*hi - *lo < 1e-10 && generation_range < 1e-10) return true;
    }
    return false;
  }

  Problem problem_;
  Rng rng_;
  int n_;
  bool separable_;  ///< sep-CMA-ES: cov_ holds only the diagonal (n × 1), basis_ is unused
  double sigma0_;
  double chi_n_ = 0.0;
  int lambda_ = 0, mu_ = 0;
  Eigen::VectorXd weights_;
  double mu_eff_ = 0.0, cc_ = 0.0, cs_ = 0.0, c1_ = 0.0, cmu_ = 0.0, damps_ = 0.0;

  Eigen::VectorXd mean_, ps_, pc_, scales_;
  Eigen::MatrixXd cov_, basis_;
  double sigma_ = 0.0;
  double min_eigen_ = 1.0, max_eigen_ = 1.0;
  std::int64_t generation_ = 0, eigen_generation_ = 0;
  std::deque<double> history_;  ///< best score of each recent generation

  std::vector<Eigen::VectorXd> steps_;    ///< y_k of the pending generation
  std::vector<Eigen::VectorXd> pending_;  ///< x_k = m + σ·y_k
  Eigen::VectorXd best_;
  double best_fitness_;
  std::int64_t evaluations_ = 0;
};

}  // namespace

std::unique_ptr<Optimizer> MakeCmaEs(const OptimizerConfig& config, const Problem& problem) {
  return std::make_unique<CmaEs>(problem, config.seed, config.population);
}

}  // namespace hexapod::evolve_internal
