// The LCNN formula (notes/lcnn.md), the only place it is written down in code:
//
//   σ(k, h) = 1 / (1 + exp(−k·h))
//   d_μj    = w_μj · (x − r_μ)                    w_μj = row j of W_μ (n×n)
//   l_μj    = σ(k, d_μj + 1) − σ(k, d_μj − 1)     ridge of width 2/|w_μj|, height tanh(k/2)
//   L_μ     = σ(k, Σ_j l_μj − (n − ½))            cluster: an "AND" of its n ridges
//   y(x)    = Σ_μ v_μ · L_μ                       linear output, no bias
//
// Ridges() evaluates σ(k, d ± 1) and Clusters() the outer σ; every path (one row, batch,
// gradient) goes through these two.
//
// Evaluation: with a = exp(−k·d), σ(k, d + 1) = 1/(1 + a·e^(−k)) and σ(k, d − 1) = 1/(1 + a·e^k),
// so a ridge costs one exp. k·d is clamped to ±kMaxExponent so that a is a finite positive
// normal number; a·e^(±k) may overflow to +inf, giving 1/(1 + inf) = 0, never NaN. The clamp
// changes nothing visible while kMaxExponent − k ≫ 37 (both sigmoids are then saturated to the
// last bit), so slopes above kOneExpMaxSlope take two clamped exps per ridge instead.
//
// Gradients (p = σ(k(d+1)), q = σ(k(d−1))):
//   ∂y/∂v_μ   = L_μ
//   δ_μ       = v_μ · k · L_μ(1 − L_μ)
//   g_μj      = k · [p(1 − p) − q(1 − q)]
//   ∂y/∂w_μji = δ_μ · g_μj · (x_i − r_μi)
//   ∂y/∂r_μi  = −δ_μ · Σ_j g_μj · w_μji
//
// exp is our own vectorisable Exp (glibc's exp in a loop is a call per element and Eigen's
// SSE2 exp is slower still). Single-row and batch paths do the same operations in the same
// order, so they agree to the last bit on x86-64; tests allow a few ulps.

#include "sim/learn/lcnn.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace hexapod {
namespace {

constexpr int kMaxInputs = 32;
constexpr int kMaxClusters = 1024;
// exp(±700) is finite and normal, so a = exp(−clamp(k·d)) is never 0 or inf.
constexpr double kMaxExponent = 700.0;
// Up to this slope one clamped exp per ridge is exact (kMaxExponent − k > 37 with margin).
constexpr double kOneExpMaxSlope = 600.0;
// Rows per block in the batch paths: a block's temporaries (a few 256×n arrays) stay in cache.
constexpr Eigen::Index kBlockRows = 256;

[[noreturn]] void Fail(const std::string& message) { throw std::invalid_argument(message); }

/// Clamps to ±kMaxExponent (NaN stays NaN). Ternaries, not std::clamp, so that loops vectorise.
inline double Clamp(double h) {
  const double low = h < -kMaxExponent ? -kMaxExponent : h;
  return low > kMaxExponent ? kMaxExponent : low;
}

/// exp(x) for |x| ≤ kMaxExponent, written so that loops over it vectorise (std::exp calls do
/// not, and Eigen's SSE2 exp is slower than glibc's scalar one). x = n·ln2 + r with |r| ≤ ½ln2
/// (Cody–Waite, fdlibm's split of ln2), e^r by its degree-13 Taylor polynomial (truncation
/// < 2e-16 relative), 2^n assembled from exponent bits. At most 1.2 ulp off (measured).
inline double Exp(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 0x1.8p52;  // adding it rounds to an integer kept in the low bits
  const double shifted = x * kLog2e + kShift;
  const double n = shifted - kShift;
  const double r = (x - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 6227020800.0;
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // The low 12 bits of `shifted` hold n (two's complement); n + 1023 ∈ [13, 2033] here.
  const std::uint64_t two_to_n = (std::bit_cast<std::uint64_t>(shifted) + 1023) << 52;
  return p * std::bit_cast<double>(two_to_n);
}

/// Constants of one evaluation: k, e^(−k), e^k, n − ½.
struct Slope {
  explicit Slope(const LcnnShape& shape)
      : k(shape.slope),
        exp_minus_k(std::exp(-shape.slope)),
        exp_plus_k(std::exp(shape.slope)),
        bias(shape.inputs - 0.5),
        one_exp(shape.slope >= 0.0 && shape.slope <= kOneExpMaxSlope) {}
  double k, exp_minus_k, exp_plus_k, bias;
  bool one_exp;  ///< the one-exp trick is exact to rounding
};

/// σ(k, d + 1) and σ(k, d − 1) for d[0 … count−1] (overwritten: d is scratch), handed to
/// sink(t, p, q). Separate passes: fused with Exp, GCC specialises the clamped branches and
/// stops vectorising.
template <typename Sink>
inline void Ridges(double* d, Eigen::Index count, const Slope& c, Sink&& sink) {
  if (c.one_exp) {
    for (Eigen::Index t = 0; t < count; ++t) d[t] = -Clamp(c.k * d[t]);
    for (Eigen::Index t = 0; t < count; ++t) {
      const double a = Exp(d[t]);
      sink(t, 1.0 / (1.0 + a * c.exp_minus_k), 1.0 / (1.0 + a * c.exp_plus_k));
    }
  } else {
    for (Eigen::Index t = 0; t < count; ++t) {
      sink(t, 1.0 / (1.0 + Exp(-Clamp(c.k * (d[t] + 1.0)))),
           1.0 / (1.0 + Exp(-Clamp(c.k * (d[t] - 1.0)))));
    }
  }
}

/// L = σ(k, s) in place, for s = Σ_j l_j − (n − ½).
inline void Clusters(double* s, Eigen::Index count, const Slope& c) {
  for (Eigen::Index t = 0; t < count; ++t) s[t] = -Clamp(c.k * s[t]);
  for (Eigen::Index t = 0; t < count; ++t) s[t] = 1.0 / (1.0 + Exp(s[t]));
}

/// Shape checks every constructor needs before it can size anything (the slope is Validate's).
void CheckStructure(const LcnnShape& shape) {
  if (shape.inputs < 1 || shape.inputs > kMaxInputs) {
    Fail("lcnn: inputs must be 1.." + std::to_string(kMaxInputs) + ", got " +
         std::to_string(shape.inputs));
  }
  if (shape.clusters < 1 || shape.clusters > kMaxClusters) {
    Fail("lcnn: clusters must be 1.." + std::to_string(kMaxClusters) + ", got " +
         std::to_string(shape.clusters));
  }
}

void CheckParamsShape(const LcnnShape& shape, const Eigen::MatrixXd& params) {
  if (params.rows() != shape.RowsPerCluster() || params.cols() != shape.clusters) {
    Fail("lcnn: params must be " + std::to_string(shape.RowsPerCluster()) + " × " +
         std::to_string(shape.clusters) + " (n² + n + 1 rows, one column per cluster), got " +
         std::to_string(params.rows()) + " × " + std::to_string(params.cols()));
  }
}

void CheckBatchInput(const LcnnShape& shape, const Eigen::MatrixXd& x) {
  if (x.cols() != shape.inputs) {
    Fail("lcnn: input matrix has " + std::to_string(x.cols()) + " columns, network has " +
         std::to_string(shape.inputs) + " inputs");
  }
}

/// Scratch of the batch paths for one block of rows, allocated once per call. Column-major
/// blocks: column i of z is x_i − r_i over the block's rows, and so on.
struct BlockScratch {
  explicit BlockScratch(int n)
      : z(kBlockRows, n), d(kBlockRows), p(kBlockRows, n), q(kBlockRows, n), cluster(kBlockRows) {}
  Eigen::MatrixXd z;
  Eigen::VectorXd d;
  Eigen::MatrixXd p, q;
  Eigen::VectorXd cluster;  ///< L over the block
};

/// Evaluates the cluster whose params column is `col` on rows [begin, begin + rows) of x into
/// scratch.cluster; with keep_ridges also leaves z, p and q there for the gradient. Plain loops
/// over rows: each one is contiguous and vectorises.
void EvaluateCluster(const Eigen::MatrixXd& x, Eigen::Index begin, Eigen::Index rows,
                     const double* col, int n, const Slope& c, bool keep_ridges, BlockScratch& w) {
  const double* r = col + n * n;
  for (int i = 0; i < n; ++i) {
    const double* xi = x.col(i).data() + begin;
    double* zi = w.z.col(i).data();
    for (Eigen::Index t = 0; t < rows; ++t) zi[t] = xi[t] - r[i];
  }
  double* sum = w.cluster.data();
  for (Eigen::Index t = 0; t < rows; ++t) sum[t] = -c.bias;
  double* d = w.d.data();
  for (int j = 0; j < n; ++j) {
    const double* wj = col + j * n;  // row j of W
    const double* z0 = w.z.col(0).data();
    for (Eigen::Index t = 0; t < rows; ++t) d[t] = wj[0] * z0[t];
    for (int i = 1; i < n; ++i) {
      const double* zi = w.z.col(i).data();
      for (Eigen::Index t = 0; t < rows; ++t) d[t] += wj[i] * zi[t];
    }
    if (keep_ridges) {
      double* p = w.p.col(j).data();
      double* q = w.q.col(j).data();
      Ridges(d, rows, c, [&](Eigen::Index t, double pt, double qt) {
        p[t] = pt;
        q[t] = qt;
        sum[t] += pt - qt;
      });
    } else {
      Ridges(d, rows, c, [&](Eigen::Index t, double pt, double qt) { sum[t] += pt - qt; });
    }
  }
  Clusters(sum, rows, c);
}

}  // namespace

double LcnnShape::MinSlope(int inputs) {
  // At a cluster's centre every ridge is tanh(k/2), so Σl > n − ½ needs tanh(k/2) > 1 − 1/(2n).
  return 2.0 * std::atanh(1.0 - 1.0 / (2.0 * inputs));
}

void LcnnShape::Validate() const {
  CheckStructure(*this);
  if (!std::isfinite(slope) || !(slope > MinSlope(inputs))) {
    Fail("lcnn: slope must be finite and above " + std::to_string(MinSlope(inputs)) + " for " +
         std::to_string(inputs) + " inputs (a cluster never switches on below it), got " +
         std::to_string(slope));
  }
}

Lcnn::Lcnn(const LcnnShape& shape) : shape_(shape) {
  CheckStructure(shape_);
  params_.setZero(shape_.RowsPerCluster(), shape_.clusters);
}

Lcnn::Lcnn(const LcnnShape& shape, Eigen::MatrixXd params)
    : shape_(shape), params_(std::move(params)) {
  CheckStructure(shape_);
  CheckParamsShape(shape_, params_);
}

double Lcnn::Forward(const double* x) const {
  // Clusters go in chunks: first every ridge's projection d, then one Ridges() loop over all of
  // the chunk's ridges (long enough to vectorise), then the clusters.
  constexpr int kChunk = 16;
  const int n = shape_.inputs;
  const int rows_per_cluster = shape_.RowsPerCluster();
  const Slope c(shape_);
  double z[kMaxInputs];
  double ridge[kChunk * kMaxInputs];
  double cluster[kChunk];
  double y = 0.0;
  for (int first = 0; first < shape_.clusters; first += kChunk) {
    const int count = std::min(kChunk, shape_.clusters - first);
    for (int mu = 0; mu < count; ++mu) {
      const double* col = params_.data() + static_cast<Eigen::Index>(first + mu) * rows_per_cluster;
      const double* r = col + n * n;
      for (int i = 0; i < n; ++i) z[i] = x[i] - r[i];
      for (int j = 0; j < n; ++j) {
        const double* wj = col + j * n;
        double d = wj[0] * z[0];
        for (int i = 1; i < n; ++i) d += wj[i] * z[i];
        ridge[mu * n + j] = d;
      }
    }
    Ridges(ridge, count * n, c, [&](Eigen::Index t, double p, double q) { ridge[t] = p - q; });
    for (int mu = 0; mu < count; ++mu) {
      double sum = -c.bias;
      for (int j = 0; j < n; ++j) sum += ridge[mu * n + j];
      cluster[mu] = sum;
    }
    Clusters(cluster, count, c);
    for (int mu = 0; mu < count; ++mu) {
      y += params_(rows_per_cluster - 1, first + mu) * cluster[mu];
    }
  }
  return y;
}

Eigen::VectorXd Lcnn::Forward(const Eigen::MatrixXd& x) const {
  CheckBatchInput(shape_, x);
  const int n = shape_.inputs;
  const Slope c(shape_);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(x.rows());
  BlockScratch scratch(n);
  for (Eigen::Index begin = 0; begin < x.rows(); begin += kBlockRows) {
    const Eigen::Index rows = std::min(kBlockRows, x.rows() - begin);
    double* y_block = y.data() + begin;
    for (int mu = 0; mu < shape_.clusters; ++mu) {
      const double* col = params_.col(mu).data();
      EvaluateCluster(x, begin, rows, col, n, c, /*keep_ridges=*/false, scratch);
      const double v = col[n * n + n];
      const double* cluster = scratch.cluster.data();
      for (Eigen::Index t = 0; t < rows; ++t) y_block[t] += v * cluster[t];
    }
  }
  return y;
}

namespace {

/// Adds Σ_t weight_t·∂y_t/∂θ of the cluster whose params column is `col` over one block (whose
/// ridges EvaluateCluster left in w, keep_ridges = true) into g, that cluster's gradient column.
/// Overwrites w.p. delta and grad_w are scratch (kBlockRows and n × n).
void AccumulateClusterGradient(BlockScratch& w, Eigen::Index rows, const double* col, int n,
                               const Slope& c, const double* weight_block, Eigen::VectorXd& delta,
                               Eigen::MatrixXd& grad_w, double* g) {
  const double v = col[n * n + n];
  const double* cluster = w.cluster.data();
  double* dl = delta.data();
  double grad_v = 0.0;
  for (Eigen::Index t = 0; t < rows; ++t) {
    grad_v += weight_block[t] * cluster[t];
    // δ of the notes times the caller's weight.
    dl[t] = (v * c.k) * weight_block[t] * cluster[t] * (1.0 - cluster[t]);
  }
  g[n * n + n] += grad_v;
  // h_tj = δ_t · g_tj overwrites p (p and q are not needed afterwards).
  for (int j = 0; j < n; ++j) {
    double* p = w.p.col(j).data();
    const double* q = w.q.col(j).data();
    for (Eigen::Index t = 0; t < rows; ++t) {
      p[t] = dl[t] * (c.k * (p[t] * (1.0 - p[t]) - q[t] * (1.0 - q[t])));
    }
  }
  const auto h = w.p.topRows(rows);
  grad_w.noalias() = h.transpose() * w.z.topRows(rows);
  // ∂/∂w_ji = Σ_t h_tj z_ti (W row-major in the column); ∂/∂r_i = −Σ_j (Σ_t h_tj) w_ji.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) g[j * n + i] += grad_w(j, i);
  }
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      weights(col, n, n);
  const Eigen::VectorXd h_sum = h.colwise().sum().transpose();
  for (int i = 0; i < n; ++i) g[n * n + i] -= h_sum.dot(weights.col(i));
}

}  // namespace

Eigen::VectorXd Lcnn::ForwardAndGradient(const Eigen::MatrixXd& x, const Eigen::VectorXd& weight,
                                         Eigen::MatrixXd& grad) const {
  CheckBatchInput(shape_, x);
  if (weight.size() != x.rows()) {
    Fail("lcnn: " + std::to_string(weight.size()) + " weights for " + std::to_string(x.rows()) +
         " rows");
  }
  const int n = shape_.inputs;
  const Slope c(shape_);
  grad.setZero(params_.rows(), params_.cols());
  Eigen::VectorXd y = Eigen::VectorXd::Zero(x.rows());
  BlockScratch scratch(n);
  Eigen::VectorXd delta(kBlockRows);
  Eigen::MatrixXd grad_w(n, n);  // Σ_t h_tj z_ti for one cluster and block
  for (Eigen::Index begin = 0; begin < x.rows(); begin += kBlockRows) {
    const Eigen::Index rows = std::min(kBlockRows, x.rows() - begin);
    double* y_block = y.data() + begin;
    for (int mu = 0; mu < shape_.clusters; ++mu) {
      const double* col = params_.col(mu).data();
      EvaluateCluster(x, begin, rows, col, n, c, /*keep_ridges=*/true, scratch);
      const double v = col[n * n + n];
      const double* cluster = scratch.cluster.data();
      for (Eigen::Index t = 0; t < rows; ++t) y_block[t] += v * cluster[t];
      AccumulateClusterGradient(scratch, rows, col, n, c, weight.data() + begin, delta, grad_w,
                                grad.col(mu).data());
    }
  }
  return y;
}

Eigen::VectorXd Lcnn::ResidualGradient(const Eigen::MatrixXd& x, const Eigen::VectorXd& target,
                                       const Eigen::VectorXd& sample_weight, double divisor,
                                       Eigen::MatrixXd& grad) const {
  CheckBatchInput(shape_, x);
  if (target.size() != x.rows()) {
    Fail("lcnn: " + std::to_string(target.size()) + " targets for " + std::to_string(x.rows()) +
         " rows");
  }
  const bool weighted = sample_weight.size() > 0;
  if (weighted && sample_weight.size() != x.rows()) {
    Fail("lcnn: " + std::to_string(sample_weight.size()) + " sample weights for " +
         std::to_string(x.rows()) + " rows");
  }
  const int n = shape_.inputs;
  const Slope c(shape_);
  grad.setZero(params_.rows(), params_.cols());
  Eigen::VectorXd y = Eigen::VectorXd::Zero(x.rows());
  // Every cluster's ridges for one block: the residual needs all clusters before any gradient.
  std::vector<BlockScratch> scratch(static_cast<std::size_t>(shape_.clusters), BlockScratch(n));
  Eigen::VectorXd delta(kBlockRows), residual(kBlockRows);
  Eigen::MatrixXd grad_w(n, n);
  for (Eigen::Index begin = 0; begin < x.rows(); begin += kBlockRows) {
    const Eigen::Index rows = std::min(kBlockRows, x.rows() - begin);
    double* y_block = y.data() + begin;
    for (int mu = 0; mu < shape_.clusters; ++mu) {
      const double* col = params_.col(mu).data();
      BlockScratch& w = scratch[static_cast<std::size_t>(mu)];
      EvaluateCluster(x, begin, rows, col, n, c, /*keep_ridges=*/true, w);
      const double v = col[n * n + n];
      const double* cluster = w.cluster.data();
      for (Eigen::Index t = 0; t < rows; ++t) y_block[t] += v * cluster[t];
    }
    const double* t_block = target.data() + begin;
    double* e = residual.data();
    if (weighted) {
      const double* s = sample_weight.data() + begin;
      for (Eigen::Index t = 0; t < rows; ++t) e[t] = s[t] * (y_block[t] - t_block[t]) / divisor;
    } else {
      for (Eigen::Index t = 0; t < rows; ++t) e[t] = (y_block[t] - t_block[t]) / divisor;
    }
    for (int mu = 0; mu < shape_.clusters; ++mu) {
      AccumulateClusterGradient(scratch[static_cast<std::size_t>(mu)], rows, params_.col(mu).data(),
                                n, c, e, delta, grad_w, grad.col(mu).data());
    }
  }
  return y;
}

void Lcnn::Validate() const {
  shape_.Validate();
  CheckParamsShape(shape_, params_);
  if (!params_.allFinite()) Fail("lcnn: params contain a non-finite value");
}

void LcnnScaling::Validate(int inputs) const {
  if (in_offset.size() != inputs || in_scale.size() != inputs) {
    Fail("lcnn scaling: in_offset and in_scale must have " + std::to_string(inputs) +
         " entries, got " + std::to_string(in_offset.size()) + " and " +
         std::to_string(in_scale.size()));
  }
  if (!in_offset.allFinite()) Fail("lcnn scaling: in_offset must be finite");
  if (!in_scale.allFinite() || (in_scale.array() == 0.0).any()) {
    Fail("lcnn scaling: in_scale must be finite and non-zero");
  }
  if (!std::isfinite(out_offset)) Fail("lcnn scaling: out_offset must be finite");
  if (!std::isfinite(out_scale) || out_scale == 0.0) {
    Fail("lcnn scaling: out_scale must be finite and non-zero");
  }
}

double LcnnModel::Predict(const double* raw_inputs) const {
  const int n = net.shape().inputs;
  double x[kMaxInputs];
  for (int i = 0; i < n; ++i) x[i] = (raw_inputs[i] - scaling.in_offset[i]) * scaling.in_scale[i];
  return scaling.out_offset + scaling.out_scale * net.Forward(x);
}

void LcnnModel::Validate() const {
  net.Validate();
  scaling.Validate(net.shape().inputs);
}

}  // namespace hexapod
