#pragma once
// The local cluster neural network of SPEC §6 and notes/lcnn.md: forward pass, analytic
// gradients, and the model (network + scaling + provenance) that a joint controller runs.
// Pure math on Eigen: no I/O here (model files are api/lcnn_codec).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace hexapod {

struct LcnnShape {
  int inputs = 6;      ///< n: 6 (angles + foot force) or 9 (+ joint rates)
  int clusters = 16;   ///< m
  double slope = 6.0;  ///< k, the sigmoid slope, global

  int RowsPerCluster() const { return inputs * inputs + inputs + 1; }  ///< n² + n + 1
  int WeightCount() const { return clusters * RowsPerCluster(); }      ///< m(n² + n + 1)
  int NeuronCount() const { return clusters * (2 * inputs + 1); }      ///< m(2n + 1)
  /// A cluster only switches on when k > 2·atanh(1 − 1/(2n)) (≈ 3.14 for n = 6).
  static double MinSlope(int inputs);
  /// Throws std::invalid_argument naming the field: inputs 1..32, clusters 1..1024,
  /// slope finite and above MinSlope.
  void Validate() const;
};

/// y(x) = Σ_μ v_μ · L_μ(x), L_μ = σ(k, Σ_j l_μj − (n − ½)),
/// l_μj = σ(k, d_μj + 1) − σ(k, d_μj − 1), d_μj = w_μj · (x − r_μ), σ(k, h) = 1/(1 + e^(−k·h)).
///
/// Parameters are one matrix, the GA genotype: (n² + n + 1) rows × m columns, one column per
/// cluster; rows 0 … n²−1 hold W_μ row-major (row j of W_μ is w_μj), rows n² … n²+n−1 hold r_μ,
/// the last row holds v_μ.
class Lcnn {
 public:
  explicit Lcnn(const LcnnShape& shape);                 ///< all weights zero
  Lcnn(const LcnnShape& shape, Eigen::MatrixXd params);  ///< throws on a shape mismatch

  const LcnnShape& shape() const { return shape_; }
  const Eigen::MatrixXd& params() const { return params_; }
  Eigen::MatrixXd& params() { return params_; }

  /// y for one input vector of length n (already scaled). No allocation.
  double Forward(const double* x) const;
  /// y for every row of x (rows × n), vectorised over rows.
  Eigen::VectorXd Forward(const Eigen::MatrixXd& x) const;
  /// Σ over rows of weight[row]·∂y/∂θ, into grad (same layout as params, overwritten); returns
  /// y per row. With weight = e (y − t) this is the gradient of ½Σe².
  Eigen::VectorXd ForwardAndGradient(const Eigen::MatrixXd& x, const Eigen::VectorXd& weight,
                                     Eigen::MatrixXd& grad) const;
  /// The training pass fused: y for every row, then the gradient of the weighted squared error,
  /// grad = Σ_t e_t·∂y_t/∂θ with e_t = s_t·(y_t − target_t)/divisor (s_t = sample_weight[t],
  /// or 1 when sample_weight is empty), in one sweep over the rows. Equals ForwardAndGradient
  /// with weight = e bit for bit, without the separate Forward that computing e first costs.
  /// Returns y.
  Eigen::VectorXd ResidualGradient(const Eigen::MatrixXd& x, const Eigen::VectorXd& target,
                                   const Eigen::VectorXd& sample_weight, double divisor,
                                   Eigen::MatrixXd& grad) const;

  /// Throws std::invalid_argument when any parameter is not finite or the shape is bad.
  void Validate() const;

 private:
  LcnnShape shape_;
  Eigen::MatrixXd params_;
};

/// Affine maps between physical units and the network's: x_net = (x − in_offset) ⊙ in_scale,
/// y = out_offset + out_scale · y_net.
struct LcnnScaling {
  Eigen::VectorXd in_offset, in_scale;
  double out_offset = 0.0, out_scale = 1.0;
  void Validate(int inputs) const;  ///< sizes match, all finite, scales non-zero
};

/// Where a model came from (kept in its file).
struct LcnnProvenance {
  std::string data_sha256;  ///< of the training data file
  std::uint64_t seed = 0;
  int epochs = 0;
  std::size_t train_rows = 0, test_rows = 0;
  double train_mse = 0.0, test_mse = 0.0;  ///< N·m²
  double learning_rate = 0.0;
  std::string created_by;  ///< program and version
};

/// A trained controller network: what a model file holds.
struct LcnnModel {
  Lcnn net{LcnnShape{}};
  LcnnScaling scaling;
  std::string joint;  ///< e.g. "leg1.hip1": the joint it was trained for
  LcnnProvenance provenance;

  /// Torque (N·m) for raw inputs (physical units, length n). No allocation.
  double Predict(const double* raw_inputs) const;
  void Validate() const;
};

}  // namespace hexapod
