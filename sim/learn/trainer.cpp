// Supervised LCNN training, notes/lcnn.md's recipe:
//  1. Scale every input to [−1, 1] by the training set's min/max and standardise the target.
//  2. Centres r_μ by k-means++ seeding (D² sampling) plus a few Lloyd iterations on the scaled
//     training inputs; W_μ = I/ρ with ±5 % seeded noise, ρ = the mean distance from a centre to
//     its nearest neighbour; v by ridge-regularised linear least squares for these clusters.
//  3. Full-batch Adam (β1 0.9, β2 0.999, ε 1e-8) on ½·mean(e²) in scaled units; every
//     `least_squares_every` epochs v is re-solved by least squares (Adam's first moment for v is
//     cleared, since the old momentum points away from the new optimum).
//  4. At those same epochs, a cluster that fires nowhere on the training set (L_μ < ½ on every
//     row: no row inside its support) is re-seeded at the worst-fitted row.
// Random numbers come from std::mt19937_64 through our own integer/real mappings and
// Fisher–Yates shuffle, never std:: distributions, so results do not depend on the library.

#include "sim/learn/trainer.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace hexapod {
namespace {

constexpr double kBeta1 = 0.9;
constexpr double kBeta2 = 0.999;
constexpr double kAdamEpsilon = 1e-8;
constexpr int kLloydIterations = 5;
constexpr double kInitNoise = 0.05;   ///< relative noise on W = I/ρ
constexpr double kRidge = 1e-6;       ///< on the Gram matrix of mean-normalised activations
constexpr double kFiresAbove = 0.5;   ///< L_μ above this on some row: the cluster is alive
constexpr double kMinSpacing = 1e-3;  ///< ρ floor (duplicate centres) in scaled units
constexpr auto kProgressInterval = std::chrono::milliseconds(100);

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

/// Uniform integer in [0, bound), bound ≥ 1: rejection keeps it unbiased.
std::uint64_t UniformBelow(std::mt19937_64& rng, std::uint64_t bound) {
  const std::uint64_t threshold = (0 - bound) % bound;  // 2^64 mod bound
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= threshold) return r % bound;
  }
}

/// Uniform real in [0, 1) with 53 random bits.
double Uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// A seeded permutation of 0 … rows−1 (Fisher–Yates).
std::vector<Eigen::Index> Permutation(std::size_t rows, std::uint64_t seed) {
  std::vector<Eigen::Index> order(rows);
  for (std::size_t i = 0; i < rows; ++i) order[i] = static_cast<Eigen::Index>(i);
  std::mt19937_64 rng(seed);
  for (std::size_t i = rows; i > 1; --i) {
    const std::size_t j = UniformBelow(rng, i);
    std::swap(order[i - 1], order[j]);
  }
  return order;
}

Dataset TakeRows(const Dataset& all, const std::vector<Eigen::Index>& order, std::size_t first,
                 std::size_t count) {
  Dataset out;
  out.x.resize(static_cast<Eigen::Index>(count), all.x.cols());
  out.y.resize(static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    out.x.row(row) = all.x.row(order[first + i]);
    out.y(row) = all.y(order[first + i]);
  }
  return out;
}

void CheckConsistent(const Dataset& data, const char* name) {
  if (data.x.rows() != data.y.size()) {
    Fail(std::string(name) + ": x has " + std::to_string(data.x.rows()) + " rows but y has " +
         std::to_string(data.y.size()));
  }
}

/// Rows, sizes and finiteness; an empty test set is fine.
void CheckData(const Dataset& data, const char* name, bool allow_empty, Eigen::Index inputs) {
  CheckConsistent(data, name);
  if (data.rows() == 0) {
    if (!allow_empty) Fail(std::string(name) + ": no rows");
    return;
  }
  if (data.x.cols() != inputs) {
    Fail(std::string(name) + ": " + std::to_string(data.x.cols()) + " input columns, expected " +
         std::to_string(inputs));
  }
  if (!data.x.allFinite()) Fail(std::string(name) + ": x contains a non-finite value");
  if (!data.y.allFinite()) Fail(std::string(name) + ": y contains a non-finite value");
}

/// Inputs to [−1, 1] by min/max, target to zero mean and unit variance; a constant column or
/// target gets scale 1.
LcnnScaling FitScaling(const Dataset& train) {
  LcnnScaling s;
  const Eigen::Index n = train.x.cols();
  s.in_offset.resize(n);
  s.in_scale.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double lo = train.x.col(i).minCoeff();
    const double hi = train.x.col(i).maxCoeff();
    s.in_offset(i) = 0.5 * lo + 0.5 * hi;  // halves first: no overflow
    const double scale = 1.0 / (0.5 * hi - 0.5 * lo);
    s.in_scale(i) = (hi > lo && std::isfinite(scale)) ? scale : 1.0;
  }
  const double rows = static_cast<double>(train.y.size());
  s.out_offset = train.y.mean();
  const double variance = (train.y.array() - s.out_offset).square().sum() / rows;
  const double deviation = std::sqrt(variance);
  s.out_scale = (deviation > 0.0 && std::isfinite(deviation)) ? deviation : 1.0;
  return s;
}

/// x_net = (x − in_offset) ⊙ in_scale, the same expression LcnnModel::Predict evaluates.
Eigen::MatrixXd ScaleInputs(const Eigen::MatrixXd& x, const LcnnScaling& s) {
  Eigen::MatrixXd out(x.rows(), x.cols());
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    out.col(i) = (x.col(i).array() - s.in_offset(i)) * s.in_scale(i);
  }
  return out;
}

/// Mean of (out_offset + out_scale·y_net − y)²: the physical MSE, one formula for the curves and
/// MeanSquaredError so that they agree exactly.
double PhysicalMse(const Eigen::VectorXd& y_net, const Eigen::VectorXd& y, const LcnnScaling& s) {
  if (y.size() == 0) return 0.0;
  return ((s.out_offset + s.out_scale * y_net.array()) - y.array()).square().mean();
}

/// L_μ on every row (rows × m), each cluster evaluated as a one-cluster network with v = 1, so
/// that the formula lives in lcnn.cpp only.
Eigen::MatrixXd ClusterActivations(const Lcnn& net, const Eigen::MatrixXd& x) {
  const LcnnShape& shape = net.shape();
  const LcnnShape one{shape.inputs, 1, shape.slope};
  Eigen::MatrixXd phi(x.rows(), shape.clusters);
  for (int mu = 0; mu < shape.clusters; ++mu) {
    Eigen::MatrixXd col = net.params().col(mu);
    col(shape.RowsPerCluster() - 1) = 1.0;
    phi.col(mu) = Lcnn(one, std::move(col)).Forward(x);
  }
  return phi;
}

/// v minimising mean((Φv − t)²) + kRidge·|v|².
Eigen::VectorXd SolveOutputWeights(const Eigen::MatrixXd& phi, const Eigen::VectorXd& target) {
  const double rows = static_cast<double>(phi.rows());
  Eigen::MatrixXd gram = phi.transpose() * phi / rows;
  gram.diagonal().array() += kRidge;
  const Eigen::VectorXd rhs = phi.transpose() * target / rows;
  return gram.ldlt().solve(rhs);
}

/// m centres: k-means++ seeding, then Lloyd iterations (an empty cell keeps its centre).
Eigen::MatrixXd ChooseCentres(const Eigen::MatrixXd& x, int m, std::mt19937_64& rng) {
  const Eigen::Index rows = x.rows();
  Eigen::MatrixXd centres(m, x.cols());
  centres.row(0) = x.row(static_cast<Eigen::Index>(UniformBelow(rng, rows)));
  Eigen::VectorXd nearest = (x.rowwise() - centres.row(0)).rowwise().squaredNorm();
  for (int c = 1; c < m; ++c) {
    const double total = nearest.sum();
    Eigen::Index pick = 0;
    if (total > 0.0) {
      // D² sampling: row i with probability nearest(i) / total.
      const double u = Uniform01(rng) * total;
      double running = 0.0;
      pick = rows - 1;
      for (Eigen::Index i = 0; i < rows; ++i) {
        running += nearest(i);
        if (u < running && nearest(i) > 0.0) {
          pick = i;
          break;
        }
      }
    } else {
      pick = static_cast<Eigen::Index>(UniformBelow(rng, rows));  // fewer distinct rows than m
    }
    centres.row(c) = x.row(pick);
    nearest = nearest.cwiseMin((x.rowwise() - centres.row(c)).rowwise().squaredNorm());
  }
  std::vector<int> owner(rows);
  for (int iteration = 0; iteration < kLloydIterations; ++iteration) {
    for (Eigen::Index i = 0; i < rows; ++i) {
      Eigen::Index best = 0;
      (centres.rowwise() - x.row(i)).rowwise().squaredNorm().minCoeff(&best);
      owner[i] = static_cast<int>(best);
    }
    Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(m, x.cols());
    Eigen::VectorXd counts = Eigen::VectorXd::Zero(m);
    for (Eigen::Index i = 0; i < rows; ++i) {
      sums.row(owner[i]) += x.row(i);
      counts(owner[i]) += 1.0;
    }
    for (int c = 0; c < m; ++c) {
      if (counts(c) > 0.0) centres.row(c) = sums.row(c) / counts(c);
    }
  }
  return centres;
}

/// ρ: mean distance from a centre to its nearest other centre (1 for a single cluster).
double TypicalSpacing(const Eigen::MatrixXd& centres) {
  const Eigen::Index m = centres.rows();
  if (m < 2) return 1.0;
  double total = 0.0;
  for (Eigen::Index c = 0; c < m; ++c) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index o = 0; o < m; ++o) {
      if (o != c) best = std::min(best, (centres.row(c) - centres.row(o)).norm());
    }
    total += best;
  }
  return std::max(total / static_cast<double>(m), kMinSpacing);
}

/// Column mu of the params: W = I/ρ with seeded relative noise, r = centre, v = 0.
void SeedCluster(Eigen::MatrixXd& params, int mu, int n, const Eigen::RowVectorXd& centre,
                 double spacing, std::mt19937_64& rng) {
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double noise = kInitNoise * (2.0 * Uniform01(rng) - 1.0);
      params(j * n + i, mu) = ((i == j ? 1.0 : 0.0) + noise) / spacing;
    }
  }
  for (int i = 0; i < n; ++i) params(n * n + i, mu) = centre(i);
  params(n * n + n, mu) = 0.0;
}

/// Re-seeds every cluster that fires nowhere at the worst-fitted rows (distinct rows, ties to the
/// lower index); returns the re-seeded columns.
std::vector<int> ReseedDeadClusters(Eigen::MatrixXd& params, const Eigen::MatrixXd& phi,
                                    const Eigen::MatrixXd& x, const Eigen::VectorXd& target, int n,
                                    double spacing, std::mt19937_64& rng) {
  std::vector<int> dead;
  for (int mu = 0; mu < phi.cols(); ++mu) {
    if (!(phi.col(mu).maxCoeff() > kFiresAbove)) dead.push_back(mu);
  }
  if (dead.empty()) return dead;
  const Eigen::VectorXd v = params.row(n * n + n).transpose();
  Eigen::ArrayXd misfit = (phi * v - target).array().abs();
  for (int mu : dead) {
    Eigen::Index worst = 0;
    misfit.maxCoeff(&worst);  // first maximum: deterministic
    SeedCluster(params, mu, n, x.row(worst), spacing, rng);
    misfit(worst) = -1.0;
  }
  return dead;
}

}  // namespace

DatasetSplit SplitDataset(const Dataset& all, double test_fraction, std::uint64_t seed) {
  CheckConsistent(all, "dataset");
  if (!std::isfinite(test_fraction) || test_fraction < 0.0 || test_fraction > 1.0) {
    Fail("split: test_fraction must be in [0, 1], got " + std::to_string(test_fraction));
  }
  const std::size_t rows = all.rows();
  const auto test_rows =
      static_cast<std::size_t>(std::llround(test_fraction * static_cast<double>(rows)));
  const std::vector<Eigen::Index> order = Permutation(rows, seed);
  DatasetSplit split;
  split.train = TakeRows(all, order, 0, rows - test_rows);
  split.test = TakeRows(all, order, rows - test_rows, test_rows);
  return split;
}

Dataset SubsetRows(const Dataset& all, std::size_t rows, std::uint64_t seed) {
  CheckConsistent(all, "dataset");
  if (rows > all.rows()) {
    Fail("subset: asked for " + std::to_string(rows) + " rows of " + std::to_string(all.rows()));
  }
  return TakeRows(all, Permutation(all.rows(), seed), 0, rows);
}

void TrainConfig::Validate() const {
  if (clusters < 1 || clusters > 1024) {
    Fail("train: clusters must be 1..1024, got " + std::to_string(clusters));
  }
  if (!std::isfinite(slope) || !(slope > 0.0)) {
    Fail("train: slope must be finite and positive, got " + std::to_string(slope));
  }
  if (epochs < 0) Fail("train: epochs must be ≥ 0, got " + std::to_string(epochs));
  if (!std::isfinite(learning_rate) || !(learning_rate > 0.0)) {
    Fail("train: learning_rate must be finite and positive, got " + std::to_string(learning_rate));
  }
  if (least_squares_every < 0) {
    Fail("train: least_squares_every must be ≥ 0, got " + std::to_string(least_squares_every));
  }
}

TrainResult TrainLcnn(const Dataset& train, const Dataset& test, const TrainConfig& config,
                      const ProgressFn& progress, const CancelToken* cancel) {
  config.Validate();
  CheckData(train, "training set", /*allow_empty=*/false, train.x.cols());
  CheckData(test, "test set", /*allow_empty=*/true, train.x.cols());
  const LcnnShape shape{static_cast<int>(train.x.cols()), config.clusters, config.slope};
  shape.Validate();  // inputs 1..32 and the slope against MinSlope(n)
  const int n = shape.inputs;
  const int v_row = n * n + n;

  TrainResult result;
  LcnnModel& model = result.model;
  model.scaling = FitScaling(train);
  const Eigen::MatrixXd x = ScaleInputs(train.x, model.scaling);
  const Eigen::VectorXd target =
      (train.y.array() - model.scaling.out_offset) / model.scaling.out_scale;
  const Eigen::MatrixXd x_test = ScaleInputs(test.x, model.scaling);
  const bool has_test = test.rows() > 0;

  // Initialisation.
  std::mt19937_64 rng(config.seed);
  Lcnn net(shape);
  const Eigen::MatrixXd centres = ChooseCentres(x, shape.clusters, rng);
  const double spacing = TypicalSpacing(centres);
  for (int mu = 0; mu < shape.clusters; ++mu) {
    SeedCluster(net.params(), mu, n, centres.row(mu), spacing, rng);
  }
  net.params().row(v_row) = SolveOutputWeights(ClusterActivations(net, x), target).transpose();

  // Adam.
  const double rows = static_cast<double>(x.rows());
  Eigen::MatrixXd grad, first_moment = Eigen::MatrixXd::Zero(net.params().rows(), shape.clusters);
  Eigen::MatrixXd second_moment = first_moment;
  double beta1_power = 1.0, beta2_power = 1.0;
  const Eigen::VectorXd no_sample_weights;
  // Capped: a huge epoch count meant to be cancelled must not reserve gigabytes up front.
  const auto reserve = static_cast<std::size_t>(std::min(config.epochs, 1 << 16));
  result.train_curve.reserve(reserve);
  if (has_test) result.test_curve.reserve(reserve);
  auto last_report = std::chrono::steady_clock::now();
  int epochs_run = 0;
  for (int epoch = 0; epoch < config.epochs; ++epoch) {
    if (cancel != nullptr && cancel->load(std::memory_order_relaxed)) break;
    // One sweep: y at the current params, the residual (y − t)/rows = ∂(½·mean e²)/∂y and the
    // gradient. That y is also the train error after the previous epoch's update.
    const Eigen::VectorXd y = net.ResidualGradient(x, target, no_sample_weights, rows, grad);
    if (epoch > 0) result.train_curve.push_back(PhysicalMse(y, train.y, model.scaling));
    beta1_power *= kBeta1;
    beta2_power *= kBeta2;
    first_moment = kBeta1 * first_moment + (1.0 - kBeta1) * grad;
    second_moment = kBeta2 * second_moment + (1.0 - kBeta2) * grad.cwiseAbs2();
    const double step = config.learning_rate / (1.0 - beta1_power);
    net.params().array() -= step * first_moment.array() /
                            ((second_moment.array() / (1.0 - beta2_power)).sqrt() + kAdamEpsilon);

    if (config.least_squares_every > 0 && (epoch + 1) % config.least_squares_every == 0) {
      Eigen::MatrixXd phi = ClusterActivations(net, x);
      if (epoch + 1 < config.epochs) {
        for (int mu : ReseedDeadClusters(net.params(), phi, x, target, n, spacing, rng)) {
          first_moment.col(mu).setZero();
          second_moment.col(mu).setZero();
          phi.col(mu) =
              ClusterActivations(Lcnn(LcnnShape{n, 1, shape.slope}, net.params().col(mu)), x)
                  .col(0);
        }
      }
      net.params().row(v_row) = SolveOutputWeights(phi, target).transpose();
      first_moment.row(v_row).setZero();
    }

    if (has_test)
      result.test_curve.push_back(PhysicalMse(net.Forward(x_test), test.y, model.scaling));
    epochs_run = epoch + 1;
    if (progress) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_report >= kProgressInterval) {
        last_report = now;
        progress(static_cast<std::size_t>(epochs_run), static_cast<std::size_t>(config.epochs));
      }
    }
  }
  // The last epoch's train error (the loop records each one at the start of the next).
  if (epochs_run > 0) {
    result.train_curve.push_back(PhysicalMse(net.Forward(x), train.y, model.scaling));
  }
  if (progress) {
    progress(static_cast<std::size_t>(epochs_run), static_cast<std::size_t>(config.epochs));
  }

  model.net = std::move(net);
  result.train_mse = MeanSquaredError(model, train);
  result.test_mse = has_test ? MeanSquaredError(model, test) : 0.0;
  LcnnProvenance& p = model.provenance;
  p.seed = config.seed;
  p.epochs = epochs_run;
  p.train_rows = train.rows();
  p.test_rows = test.rows();
  p.train_mse = result.train_mse;
  p.test_mse = result.test_mse;
  p.learning_rate = config.learning_rate;
  return result;
}

double MeanSquaredError(const LcnnModel& model, const Dataset& data) {
  CheckConsistent(data, "dataset");
  if (data.rows() == 0) return 0.0;
  if (data.x.cols() != model.net.shape().inputs) {
    Fail("mse: dataset has " + std::to_string(data.x.cols()) + " inputs, model has " +
         std::to_string(model.net.shape().inputs));
  }
  model.scaling.Validate(model.net.shape().inputs);
  return PhysicalMse(model.net.Forward(ScaleInputs(data.x, model.scaling)), data.y, model.scaling);
}

}  // namespace hexapod
