#include "sim/learn/lcnn.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace hexapod {
namespace {

double Sigma(double k, double h) { return 1.0 / (1.0 + std::exp(-k * h)); }

/// notes/lcnn.md's formula written out directly (std::exp, no tricks): the reference.
double ReferenceForward(const LcnnShape& shape, const Eigen::MatrixXd& params,
                        const Eigen::VectorXd& x) {
  const int n = shape.inputs;
  double y = 0.0;
  for (int mu = 0; mu < shape.clusters; ++mu) {
    Eigen::MatrixXd w(n, n);
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) w(j, i) = params(j * n + i, mu);
    }
    const Eigen::VectorXd r = params.col(mu).segment(n * n, n);
    const Eigen::VectorXd d = w * (x - r);
    double sum = 0.0;
    for (int j = 0; j < n; ++j) sum += Sigma(shape.slope, d(j) + 1) - Sigma(shape.slope, d(j) - 1);
    y += params(n * n + n, mu) * Sigma(shape.slope, sum - (n - 0.5));
  }
  return y;
}

/// W_μ ≈ I·[0.8, 1.5] plus noise, r_μ in [−0.5, 0.5], v_μ in [−2, 2]: clusters that overlap the
/// unit cube, so every parameter matters on rows drawn from it.
Eigen::MatrixXd RandomParams(const LcnnShape& shape, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = shape.inputs;
  Eigen::MatrixXd p(shape.RowsPerCluster(), shape.clusters);
  for (int mu = 0; mu < shape.clusters; ++mu) {
    for (int j = 0; j < n; ++j) {
      for (int i = 0; i < n; ++i) p(j * n + i, mu) = 0.3 * u(rng);
      p(j * n + j, mu) += 1.15 + 0.35 * u(rng);
    }
    for (int i = 0; i < n; ++i) p(n * n + i, mu) = 0.5 * u(rng);
    p(n * n + n, mu) = 2.0 * u(rng);
  }
  return p;
}

Eigen::MatrixXd RandomRows(Eigen::Index rows, int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd x(rows, n);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = u(rng);
  return x;
}

/// One cluster, W = I, r = 0, v given.
Lcnn UnitCluster(int n, double slope, double v) {
  Lcnn net(LcnnShape{n, 1, slope});
  for (int j = 0; j < n; ++j) net.params()(j * n + j, 0) = 1.0;
  net.params()(n * n + n, 0) = v;
  return net;
}

TEST(Lcnn, HandValueOfTheNotes) {
  // n = 2, k = 6, W = I, r = 0, x = 0: l = σ(6) − σ(−6) = 0.99505, Σl = 1.99010,
  // L = σ(6·0.49010) = 0.9498.
  const Lcnn net = UnitCluster(2, 6.0, 1.0);
  const double x[2] = {0.0, 0.0};
  const double y = net.Forward(x);
  EXPECT_NEAR(y, 0.9498, 0.5e-4);
  const double l = Sigma(6.0, 1.0) - Sigma(6.0, -1.0);
  EXPECT_NEAR(l, 0.99505, 0.5e-5);
  EXPECT_NEAR(y, Sigma(6.0, 2.0 * l - 1.5), 1e-15);
  // v scales the output linearly.
  EXPECT_NEAR(UnitCluster(2, 6.0, -2.5).Forward(x), -2.5 * y, 1e-15);
}

TEST(Lcnn, GenotypeLayoutMatchesTheNotes) {
  // n = 2: rows 0–3 hold W row-major, rows 4–5 r, row 6 v. W = [[2, 0.5], [0, 1]], r = (0.1, 0),
  // x = (0.6, 0.2): d = W(x − r) = (2·0.5 + 0.5·0.2, 0.2) = (1.1, 0.2).
  Eigen::MatrixXd p(7, 1);
  p << 2.0, 0.5, 0.0, 1.0, 0.1, 0.0, 3.0;
  const Lcnn net(LcnnShape{2, 1, 6.0}, p);
  const double x[2] = {0.6, 0.2};
  const double l0 = Sigma(6.0, 1.1 + 1) - Sigma(6.0, 1.1 - 1);
  const double l1 = Sigma(6.0, 0.2 + 1) - Sigma(6.0, 0.2 - 1);
  EXPECT_NEAR(net.Forward(x), 3.0 * Sigma(6.0, l0 + l1 - 1.5), 1e-14);
}

TEST(Lcnn, ForwardMatchesTheReferenceFormula) {
  std::mt19937_64 rng(11);
  for (const LcnnShape& shape :
       {LcnnShape{1, 3, 6.0}, LcnnShape{2, 4, 4.0}, LcnnShape{6, 16, 6.0}, LcnnShape{9, 37, 8.0}}) {
    const Lcnn net(shape, RandomParams(shape, rng));
    const Eigen::MatrixXd x = RandomRows(20, shape.inputs, rng);
    for (Eigen::Index row = 0; row < x.rows(); ++row) {
      const Eigen::VectorXd xr = x.row(row).transpose();
      const double reference = ReferenceForward(shape, net.params(), xr);
      EXPECT_NEAR(net.Forward(xr.data()), reference, 1e-13 * (1.0 + std::abs(reference)))
          << "n " << shape.inputs << " m " << shape.clusters << " row " << row;
    }
  }
}

TEST(Lcnn, ExpTrickIsAccurateOverTheWholeRange) {
  // One input, one cluster: sweep d = x − r far into both tails, where a = exp(−k·d) spans
  // the clamp, and compare with the plain formula. Slopes of 650 and 800 take the two-exp path
  // (e^(−800) underflows, so the one-exp trick would lose σ(k, d + 1) there).
  for (double slope : {2.0, 6.0, 30.0, 650.0, 800.0}) {
    const Lcnn net = UnitCluster(1, slope, 1.0);
    for (double x = -150.0; x <= 150.0; x += 0.37) {
      const Eigen::VectorXd xv = Eigen::VectorXd::Constant(1, x);
      const double reference = ReferenceForward(net.shape(), net.params(), xv);
      EXPECT_NEAR(net.Forward(&x), reference, 1e-13 * std::abs(reference) + 1e-300)
          << "k " << slope << " x " << x;
    }
  }
}

TEST(Lcnn, SingleAndBatchForwardAgree) {
  std::mt19937_64 rng(5);
  // 600 rows cross the batch path's block boundaries; 37 clusters cross the single path's chunks.
  for (const LcnnShape& shape :
       {LcnnShape{2, 3, 6.0}, LcnnShape{6, 16, 6.0}, LcnnShape{6, 37, 5.0}}) {
    const Lcnn net(shape, RandomParams(shape, rng));
    const Eigen::MatrixXd x = RandomRows(600, shape.inputs, rng);
    const Eigen::VectorXd batch = net.Forward(x);
    ASSERT_EQ(batch.size(), x.rows());
    Eigen::MatrixXd grad;
    const Eigen::VectorXd from_gradient =
        net.ForwardAndGradient(x, Eigen::VectorXd::Ones(x.rows()), grad);
    for (Eigen::Index row = 0; row < x.rows(); ++row) {
      const Eigen::VectorXd xr = x.row(row).transpose();
      const double single = net.Forward(xr.data());
      EXPECT_NEAR(batch(row), single, 1e-13 * (1.0 + std::abs(single))) << row;
      EXPECT_NEAR(from_gradient(row), single, 1e-13 * (1.0 + std::abs(single))) << row;
    }
  }
}

TEST(Lcnn, BatchForwardOfNoRowsIsEmpty) {
  const Lcnn net(LcnnShape{});
  EXPECT_EQ(net.Forward(Eigen::MatrixXd(0, 6)).size(), 0);
}

/// Σ_t weight_t · y_t: the function whose gradient ForwardAndGradient returns.
double WeightedOutput(const LcnnShape& shape, const Eigen::MatrixXd& params,
                      const Eigen::MatrixXd& x, const Eigen::VectorXd& weight) {
  return weight.dot(Lcnn(shape, params).Forward(x));
}

TEST(Lcnn, AnalyticGradientMatchesFiniteDifferences) {
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const LcnnShape& shape :
       {LcnnShape{2, 3, 6.0}, LcnnShape{2, 4, 4.0}, LcnnShape{6, 3, 6.0}, LcnnShape{6, 5, 4.5}}) {
    const Lcnn net(shape, RandomParams(shape, rng));
    const Eigen::MatrixXd x = RandomRows(7, shape.inputs, rng);
    Eigen::VectorXd weight(x.rows());
    for (Eigen::Index t = 0; t < weight.size(); ++t) weight(t) = u(rng);
    Eigen::MatrixXd grad;
    net.ForwardAndGradient(x, weight, grad);
    ASSERT_EQ(grad.rows(), shape.RowsPerCluster());
    ASSERT_EQ(grad.cols(), shape.clusters);
    // Five-point central difference: truncation O(h⁴) ≈ 1e-13 here, rounding ≈ 1e-12.
    const double h = 1e-4;
    int significant = 0;
    for (Eigen::Index c = 0; c < grad.cols(); ++c) {
      for (Eigen::Index r = 0; r < grad.rows(); ++r) {
        auto at = [&](double offset) {
          Eigen::MatrixXd p = net.params();
          p(r, c) += offset;
          return WeightedOutput(shape, p, x, weight);
        };
        const double numeric = (-at(2 * h) + 8 * at(h) - 8 * at(-h) + at(-2 * h)) / (12 * h);
        // Relative error ≤ 1e-5, measured against at least 1e-6 so that a component that is
        // zero up to rounding does not demand impossible relative accuracy.
        EXPECT_LE(std::abs(grad(r, c) - numeric), 1e-5 * std::max(std::abs(numeric), 1e-6))
            << "n " << shape.inputs << " m " << shape.clusters << " row " << r << " cluster " << c
            << ": analytic " << grad(r, c) << ", numeric " << numeric;
        if (std::abs(numeric) > 1e-3) ++significant;
      }
    }
    // The comparison means something only if most components are far from zero.
    EXPECT_GT(significant, grad.size() / 2) << "n " << shape.inputs;
  }
}

TEST(Lcnn, GradientIsLinearInTheWeights) {
  std::mt19937_64 rng(9);
  const LcnnShape shape{6, 4, 6.0};
  const Lcnn net(shape, RandomParams(shape, rng));
  const Eigen::MatrixXd x = RandomRows(300, 6, rng);
  const Eigen::VectorXd w1 = Eigen::VectorXd::Random(300), w2 = Eigen::VectorXd::Random(300);
  Eigen::MatrixXd g1, g2, g12;
  net.ForwardAndGradient(x, w1, g1);
  net.ForwardAndGradient(x, w2, g2);
  net.ForwardAndGradient(x, w1 - 3.0 * w2, g12);
  EXPECT_LT((g12 - (g1 - 3.0 * g2)).cwiseAbs().maxCoeff(), 1e-11 * g1.cwiseAbs().maxCoeff());
  EXPECT_GT(g1.cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Lcnn, ResidualGradientIsForwardAndGradientOfTheResidualBitForBit) {
  std::mt19937_64 rng(21);
  // 700 rows: several blocks and a partial last one; 9 inputs and 6 as the trainer uses them.
  for (const LcnnShape shape : {LcnnShape{9, 16, 6.0}, LcnnShape{6, 5, 4.0}}) {
    const Lcnn net(shape, RandomParams(shape, rng));
    const Eigen::MatrixXd x = RandomRows(700, shape.inputs, rng);
    const Eigen::VectorXd target = Eigen::VectorXd::Random(700);
    const Eigen::VectorXd sample = Eigen::VectorXd::Random(700).cwiseAbs();
    const double divisor = 700.0;
    const Eigen::VectorXd y_ref = net.Forward(x);

    Eigen::MatrixXd expected, fused;
    net.ForwardAndGradient(x, (y_ref - target) / divisor, expected);
    const Eigen::VectorXd y = net.ResidualGradient(x, target, Eigen::VectorXd(), divisor, fused);
    EXPECT_EQ(y, y_ref);
    EXPECT_EQ(fused, expected);
    EXPECT_GT(fused.cwiseAbs().maxCoeff(), 1e-4);

    // Sample weights scale each row's residual.
    const Eigen::VectorXd weighted_residual =
        (sample.array() * (y_ref - target).array() / divisor).matrix();
    net.ForwardAndGradient(x, weighted_residual, expected);
    net.ResidualGradient(x, target, sample, divisor, fused);
    EXPECT_EQ(fused, expected);
  }
}

TEST(Lcnn, ResidualGradientRejectsMismatchedSizes) {
  const Lcnn net(LcnnShape{6, 4, 6.0});
  Eigen::MatrixXd grad;
  const Eigen::MatrixXd x = Eigen::MatrixXd::Zero(5, 6);
  EXPECT_THROW(net.ResidualGradient(Eigen::MatrixXd::Zero(5, 5), Eigen::VectorXd::Zero(5),
                                    Eigen::VectorXd(), 5.0, grad),
               std::invalid_argument);
  EXPECT_THROW(net.ResidualGradient(x, Eigen::VectorXd::Zero(4), Eigen::VectorXd(), 5.0, grad),
               std::invalid_argument);
  EXPECT_THROW(
      net.ResidualGradient(x, Eigen::VectorXd::Zero(5), Eigen::VectorXd::Ones(3), 5.0, grad),
      std::invalid_argument);
}

TEST(LcnnShape, MinSlopeIsWhereACentredClusterSwitchesOn) {
  EXPECT_NEAR(LcnnShape::MinSlope(6), 2.0 * std::atanh(11.0 / 12.0), 1e-12);
  EXPECT_NEAR(LcnnShape::MinSlope(6), 3.14, 0.005);
  EXPECT_NEAR(LcnnShape::MinSlope(1), 2.0 * std::atanh(0.5), 1e-12);
  EXPECT_GT(LcnnShape::MinSlope(9), LcnnShape::MinSlope(6));
  // At the centre L = σ(k(n·tanh(k/2) − (n − ½))) crosses ½ exactly at MinSlope.
  for (int n : {1, 2, 6, 9}) {
    const double k0 = LcnnShape::MinSlope(n);
    const std::vector<double> centre(static_cast<std::size_t>(n), 0.0);
    EXPECT_GT(UnitCluster(n, 1.01 * k0, 1.0).Forward(centre.data()), 0.5) << n;
    EXPECT_LT(UnitCluster(n, 0.99 * k0, 1.0).Forward(centre.data()), 0.5) << n;
  }
}

TEST(LcnnShape, CountsOfTheSpec) {
  const LcnnShape shape{6, 16, 6.0};
  EXPECT_EQ(shape.RowsPerCluster(), 43);
  EXPECT_EQ(shape.WeightCount(), 688);
  EXPECT_EQ(shape.NeuronCount(), 208);
  EXPECT_EQ(Lcnn(shape).params().rows(), 43);
  EXPECT_EQ(Lcnn(shape).params().cols(), 16);
  const LcnnShape nine{9, 16, 6.0};
  EXPECT_EQ(nine.RowsPerCluster(), 91);
  EXPECT_EQ(nine.WeightCount(), 16 * 91);
  EXPECT_EQ(nine.NeuronCount(), 16 * 19);
}

TEST(LcnnShape, ValidateRejectsBadShapes) {
  EXPECT_NO_THROW((LcnnShape{6, 16, 6.0}.Validate()));
  EXPECT_NO_THROW((LcnnShape{6, 16, 3.2}.Validate()));
  EXPECT_THROW((LcnnShape{6, 16, 3.1}.Validate()), std::invalid_argument);  // below 3.1355
  EXPECT_THROW((LcnnShape{6, 16, -6.0}.Validate()), std::invalid_argument);
  EXPECT_THROW((LcnnShape{6, 16, std::nan("")}.Validate()), std::invalid_argument);
  EXPECT_THROW((LcnnShape{6, 16, std::numeric_limits<double>::infinity()}.Validate()),
               std::invalid_argument);
  EXPECT_THROW((LcnnShape{0, 16, 6.0}.Validate()), std::invalid_argument);
  EXPECT_THROW((LcnnShape{33, 16, 6.0}.Validate()), std::invalid_argument);
  EXPECT_THROW((LcnnShape{6, 0, 6.0}.Validate()), std::invalid_argument);
  EXPECT_THROW((LcnnShape{6, 1025, 6.0}.Validate()), std::invalid_argument);
}

TEST(Lcnn, ConstructorsAndValidateRejectBadParams) {
  const LcnnShape shape{6, 16, 6.0};
  EXPECT_NO_THROW(Lcnn(shape, Eigen::MatrixXd::Zero(43, 16)).Validate());
  EXPECT_THROW(Lcnn(shape, Eigen::MatrixXd::Zero(42, 16)), std::invalid_argument);
  EXPECT_THROW(Lcnn(shape, Eigen::MatrixXd::Zero(43, 15)), std::invalid_argument);
  EXPECT_THROW(Lcnn(shape, Eigen::MatrixXd::Zero(16, 43)), std::invalid_argument);
  EXPECT_THROW(Lcnn(LcnnShape{0, 16, 6.0}), std::invalid_argument);
  EXPECT_THROW(Lcnn(LcnnShape{40, 16, 6.0}), std::invalid_argument);

  Lcnn net(shape);
  net.params()(5, 3) = std::nan("");
  EXPECT_THROW(net.Validate(), std::invalid_argument);
  net.params()(5, 3) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(net.Validate(), std::invalid_argument);
  net.params()(5, 3) = 1.0;
  EXPECT_NO_THROW(net.Validate());
  net.params().resize(43, 17);  // params() is writable: Validate catches a reshaped matrix
  net.params().setZero();
  EXPECT_THROW(net.Validate(), std::invalid_argument);

  const Lcnn low_slope(LcnnShape{6, 16, 2.0});  // constructible, but not valid
  EXPECT_THROW(low_slope.Validate(), std::invalid_argument);
}

TEST(Lcnn, BatchCallsRejectMismatchedSizes) {
  const Lcnn net(LcnnShape{6, 4, 6.0});
  Eigen::MatrixXd grad;
  EXPECT_THROW(net.Forward(Eigen::MatrixXd::Zero(5, 5)), std::invalid_argument);
  EXPECT_THROW(net.ForwardAndGradient(Eigen::MatrixXd::Zero(5, 5), Eigen::VectorXd::Zero(5), grad),
               std::invalid_argument);
  EXPECT_THROW(net.ForwardAndGradient(Eigen::MatrixXd::Zero(5, 6), Eigen::VectorXd::Zero(4), grad),
               std::invalid_argument);
}

TEST(Lcnn, HugeInputsGiveNoNaN) {
  std::mt19937_64 rng(3);
  const LcnnShape shape{6, 16, 6.0};
  Lcnn net(shape, RandomParams(shape, rng));
  Eigen::MatrixXd x(4, 6);
  x.row(0).setConstant(1e6);
  x.row(1).setConstant(-1e6);
  x.row(2) << 1e6, -1e6, 1e6, -1e6, 1e6, -1e6;
  x.row(3) << 0.0, 0.0, 1e6, 0.0, 0.0, 0.0;
  for (Eigen::Index row = 0; row < x.rows(); ++row) {
    const Eigen::VectorXd xr = x.row(row).transpose();
    const double y = net.Forward(xr.data());
    EXPECT_TRUE(std::isfinite(y)) << row;
    EXPECT_NEAR(y, 0.0, 1e-12) << row;  // far from every cluster
  }
  Eigen::MatrixXd grad;
  const Eigen::VectorXd y = net.ForwardAndGradient(x, Eigen::VectorXd::Ones(4), grad);
  EXPECT_TRUE(y.allFinite());
  EXPECT_TRUE(grad.allFinite());
  EXPECT_TRUE(net.Forward(x).allFinite());

  // Extreme weights and slope as well: a·e^k overflows to inf, which must still give 0, not NaN.
  net.params().topRows(36) *= 1e6;
  const Lcnn steep(LcnnShape{6, 16, 800.0}, net.params());
  EXPECT_TRUE(steep.Forward(x).allFinite());
  EXPECT_TRUE(steep.ForwardAndGradient(x, Eigen::VectorXd::Ones(4), grad).allFinite());
  EXPECT_TRUE(grad.allFinite());
  const double origin[6] = {0, 0, 0, 0, 0, 0};
  EXPECT_TRUE(std::isfinite(steep.Forward(origin)));
}

TEST(LcnnScaling, ValidateRejectsBadScalings) {
  LcnnScaling s;
  s.in_offset = Eigen::VectorXd::Zero(6);
  s.in_scale = Eigen::VectorXd::Ones(6);
  EXPECT_NO_THROW(s.Validate(6));
  EXPECT_THROW(s.Validate(9), std::invalid_argument);
  LcnnScaling bad = s;
  bad.in_scale(2) = 0.0;
  EXPECT_THROW(bad.Validate(6), std::invalid_argument);
  bad = s;
  bad.in_offset(1) = std::nan("");
  EXPECT_THROW(bad.Validate(6), std::invalid_argument);
  bad = s;
  bad.in_scale.resize(5);
  EXPECT_THROW(bad.Validate(6), std::invalid_argument);
  bad = s;
  bad.out_scale = 0.0;
  EXPECT_THROW(bad.Validate(6), std::invalid_argument);
  bad = s;
  bad.out_offset = std::numeric_limits<double>::infinity();
  EXPECT_THROW(bad.Validate(6), std::invalid_argument);
}

TEST(LcnnModel, PredictAppliesBothScalings) {
  std::mt19937_64 rng(17);
  const LcnnShape shape{2, 3, 6.0};
  LcnnModel model;
  model.net = Lcnn(shape, RandomParams(shape, rng));
  model.scaling.in_offset = Eigen::Vector2d(10.0, -4.0);
  model.scaling.in_scale = Eigen::Vector2d(0.5, 2.0);
  model.scaling.out_offset = 3.0;
  model.scaling.out_scale = -7.0;
  EXPECT_NO_THROW(model.Validate());
  const double raw[2] = {10.6, -4.1};
  const double scaled[2] = {0.3, -0.2};
  EXPECT_NEAR(model.Predict(raw), 3.0 - 7.0 * model.net.Forward(scaled), 1e-12);
  EXPECT_NE(model.net.Forward(scaled), 0.0);

  model.scaling.in_scale = Eigen::VectorXd::Ones(3);  // sizes no longer match the network
  EXPECT_THROW(model.Validate(), std::invalid_argument);
  EXPECT_THROW(LcnnModel{}.Validate(), std::invalid_argument);  // no scaling at all
}

}  // namespace
}  // namespace hexapod
