#include "sim/learn/trainer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <stdexcept>
#include <vector>

namespace hexapod {
namespace {

/// y = sin(x0)·cos(x1) + 0.5·x2 on uniform points of [−2, 2]³.
Dataset SmoothFunction(int rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Dataset d;
  d.x.resize(rows, 3);
  d.y.resize(rows);
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < 3; ++i) d.x(r, i) = u(rng);
    d.y(r) = std::sin(d.x(r, 0)) * std::cos(d.x(r, 1)) + 0.5 * d.x(r, 2);
  }
  return d;
}

/// Row r holds x = (r, −r) and y = r: every row identifies itself.
Dataset NumberedRows(int rows) {
  Dataset d;
  d.x.resize(rows, 2);
  d.y.resize(rows);
  for (int r = 0; r < rows; ++r) {
    d.x(r, 0) = r;
    d.x(r, 1) = -r;
    d.y(r) = r;
  }
  return d;
}

std::vector<int> Ids(const Dataset& d) {
  std::vector<int> ids;
  for (Eigen::Index r = 0; r < d.y.size(); ++r) {
    EXPECT_EQ(d.x(r, 0), d.y(r));  // rows stay whole
    EXPECT_EQ(d.x(r, 1), -d.y(r));
    ids.push_back(static_cast<int>(d.y(r)));
  }
  return ids;
}

double Variance(const Eigen::VectorXd& y) { return (y.array() - y.mean()).square().mean(); }

TrainConfig QuickConfig(int epochs) {
  TrainConfig config;
  config.epochs = epochs;
  config.least_squares_every = 100;
  return config;
}

TEST(Trainer, LearnsASmoothFunction) {
  const DatasetSplit split = SplitDataset(SmoothFunction(400, 7), 0.2, 1);
  const TrainResult result = TrainLcnn(split.train, split.test, QuickConfig(500));
  const double variance = Variance(split.test.y);
  EXPECT_LT(result.test_mse, 0.05 * variance);
  EXPECT_LT(result.train_mse, 0.05 * Variance(split.train.y));
  // Training improved on the least-squares initialisation by a wide margin.
  ASSERT_FALSE(result.train_curve.empty());
  EXPECT_LT(result.train_curve.back(), 0.2 * result.train_curve.front());
  EXPECT_LT(result.test_curve.back(), 0.5 * result.test_curve.front());
  // The curves and the final figures are one computation.
  EXPECT_DOUBLE_EQ(result.train_curve.back(), result.train_mse);
  EXPECT_DOUBLE_EQ(result.test_curve.back(), result.test_mse);
  EXPECT_DOUBLE_EQ(MeanSquaredError(result.model, split.test), result.test_mse);
  EXPECT_NO_THROW(result.model.Validate());
  EXPECT_EQ(result.model.net.shape().inputs, 3);
  EXPECT_EQ(result.model.net.shape().clusters, 16);
}

TEST(Trainer, PredictMatchesTheReportedError) {
  const DatasetSplit split = SplitDataset(SmoothFunction(200, 3), 0.25, 2);
  const TrainResult result = TrainLcnn(split.train, split.test, QuickConfig(50));
  double sum = 0.0;
  for (Eigen::Index r = 0; r < split.test.x.rows(); ++r) {
    const Eigen::VectorXd x = split.test.x.row(r).transpose();
    const double e = result.model.Predict(x.data()) - split.test.y(r);
    sum += e * e;
  }
  const double mse = sum / static_cast<double>(split.test.rows());
  EXPECT_NEAR(mse, result.test_mse, 1e-12 * (1.0 + mse));
  EXPECT_GT(mse, 0.0);
}

TEST(Trainer, ScalingMapsTrainingRangeToUnitInterval) {
  Dataset d = SmoothFunction(100, 4);
  d.x.col(2).setConstant(5.0);  // a constant input gets scale 1
  const TrainResult result = TrainLcnn(d, Dataset{}, QuickConfig(1));
  const LcnnScaling& s = result.model.scaling;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR((d.x.col(i).minCoeff() - s.in_offset(i)) * s.in_scale(i), -1.0, 1e-12) << i;
    EXPECT_NEAR((d.x.col(i).maxCoeff() - s.in_offset(i)) * s.in_scale(i), 1.0, 1e-12) << i;
  }
  EXPECT_EQ(s.in_scale(2), 1.0);
  EXPECT_EQ(s.in_offset(2), 5.0);
  EXPECT_NEAR(s.out_offset, d.y.mean(), 1e-12);
  EXPECT_NEAR(s.out_scale, std::sqrt(Variance(d.y)), 1e-12);
}

TEST(Trainer, ConstantTargetIsLearnedExactlyWithoutNaN) {
  Dataset d = SmoothFunction(60, 5);
  d.y.setConstant(-2.5);
  const TrainResult result = TrainLcnn(d, d, QuickConfig(20));
  EXPECT_EQ(result.model.scaling.out_scale, 1.0);
  EXPECT_EQ(result.model.scaling.out_offset, -2.5);
  EXPECT_TRUE(result.model.net.params().allFinite());
  EXPECT_LT(result.train_mse, 1e-20);
}

TEST(Trainer, DeterministicForTheSameSeed) {
  const DatasetSplit split = SplitDataset(SmoothFunction(150, 8), 0.2, 3);
  TrainConfig config = QuickConfig(120);
  config.least_squares_every = 40;
  const TrainResult a = TrainLcnn(split.train, split.test, config);
  const TrainResult b = TrainLcnn(split.train, split.test, config);
  EXPECT_TRUE((a.model.net.params().array() == b.model.net.params().array()).all());
  EXPECT_EQ(a.train_curve, b.train_curve);
  EXPECT_EQ(a.test_curve, b.test_curve);
  EXPECT_EQ(a.test_mse, b.test_mse);
  config.seed = 2;
  const TrainResult c = TrainLcnn(split.train, split.test, config);
  EXPECT_FALSE((a.model.net.params().array() == c.model.net.params().array()).all());
}

TEST(Trainer, CurvesHaveOneEntryPerEpochAndProvenanceIsFilled) {
  const DatasetSplit split = SplitDataset(SmoothFunction(120, 9), 0.25, 4);
  TrainConfig config = QuickConfig(37);
  config.seed = 99;
  config.learning_rate = 0.003;
  config.clusters = 5;
  const TrainResult result = TrainLcnn(split.train, split.test, config);
  EXPECT_EQ(result.train_curve.size(), 37u);
  EXPECT_EQ(result.test_curve.size(), 37u);
  for (double mse : result.train_curve) EXPECT_TRUE(std::isfinite(mse) && mse > 0.0);
  const LcnnProvenance& p = result.model.provenance;
  EXPECT_EQ(p.seed, 99u);
  EXPECT_EQ(p.epochs, 37);
  EXPECT_EQ(p.train_rows, 90u);
  EXPECT_EQ(p.test_rows, 30u);
  EXPECT_EQ(p.train_mse, result.train_mse);
  EXPECT_EQ(p.test_mse, result.test_mse);
  EXPECT_EQ(p.learning_rate, 0.003);
  EXPECT_EQ(result.model.net.shape().clusters, 5);

  // Without test rows there is no test curve.
  const TrainResult no_test = TrainLcnn(split.train, Dataset{}, config);
  EXPECT_EQ(no_test.train_curve.size(), 37u);
  EXPECT_TRUE(no_test.test_curve.empty());
  EXPECT_EQ(no_test.test_mse, 0.0);
  EXPECT_EQ(no_test.model.provenance.test_rows, 0u);
  // Zero epochs: the least-squares initialisation alone.
  const TrainResult none = TrainLcnn(split.train, split.test, QuickConfig(0));
  EXPECT_TRUE(none.train_curve.empty());
  EXPECT_EQ(none.model.provenance.epochs, 0);
  EXPECT_GT(none.train_mse, 0.0);
  EXPECT_NO_THROW(none.model.Validate());
}

TEST(Trainer, ReportsProgressAndEndsWithTheTotal) {
  const Dataset d = SmoothFunction(80, 10);
  std::vector<std::size_t> done;
  const TrainResult result =
      TrainLcnn(d, Dataset{}, QuickConfig(25), [&](std::size_t epoch, std::size_t total) {
        EXPECT_EQ(total, 25u);
        done.push_back(epoch);
      });
  ASSERT_FALSE(done.empty());
  EXPECT_EQ(done.back(), 25u);
  EXPECT_TRUE(std::is_sorted(done.begin(), done.end()));
  EXPECT_LE(done.size(), 5u);  // about every 100 ms, not every epoch
}

TEST(Trainer, CancellationStopsEarlyWithAUsableModel) {
  const Dataset d = SmoothFunction(200, 11);
  CancelToken cancel{true};
  const TrainResult before = TrainLcnn(d, d, QuickConfig(1000), {}, &cancel);
  EXPECT_TRUE(before.train_curve.empty());
  EXPECT_EQ(before.model.provenance.epochs, 0);
  EXPECT_NO_THROW(before.model.Validate());

  // Cancelled from the progress callback (the first report comes after ~100 ms).
  cancel = false;
  const TrainResult during = TrainLcnn(
      d, d, QuickConfig(10'000'000), [&](std::size_t, std::size_t) { cancel = true; }, &cancel);
  EXPECT_GT(during.model.provenance.epochs, 0);
  EXPECT_LT(during.model.provenance.epochs, 10'000'000);
  EXPECT_EQ(during.train_curve.size(), static_cast<std::size_t>(during.model.provenance.epochs));
  EXPECT_EQ(during.test_curve.size(), during.train_curve.size());
  EXPECT_NO_THROW(during.model.Validate());
  EXPECT_DOUBLE_EQ(during.train_curve.back(), during.train_mse);
}

TEST(Trainer, RejectsBadData) {
  const Dataset good = SmoothFunction(50, 12);
  const TrainConfig config = QuickConfig(2);
  EXPECT_NO_THROW(TrainLcnn(good, good, config));
  EXPECT_THROW(TrainLcnn(Dataset{}, good, config), std::invalid_argument);
  Dataset bad = good;
  bad.x(3, 1) = std::nan("");
  EXPECT_THROW(TrainLcnn(bad, good, config), std::invalid_argument);
  EXPECT_THROW(TrainLcnn(good, bad, config), std::invalid_argument);
  bad = good;
  bad.y(7) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(TrainLcnn(bad, good, config), std::invalid_argument);
  bad = good;
  bad.y.conservativeResize(49);
  EXPECT_THROW(TrainLcnn(bad, good, config), std::invalid_argument);
  EXPECT_THROW(TrainLcnn(good, bad, config), std::invalid_argument);
  bad = good;
  bad.x.conservativeResize(50, 4);
  bad.x.col(3).setZero();
  EXPECT_THROW(TrainLcnn(good, bad, config), std::invalid_argument);  // test inputs ≠ train's
  Dataset wide;
  wide.x = Eigen::MatrixXd::Zero(10, 33);
  wide.y = Eigen::VectorXd::Zero(10);
  EXPECT_THROW(TrainLcnn(wide, Dataset{}, config), std::invalid_argument);
}

TEST(Trainer, RejectsBadConfig) {
  const Dataset d = SmoothFunction(30, 13);
  auto with = [](auto change) {
    TrainConfig c = QuickConfig(1);
    change(c);
    return c;
  };
  EXPECT_THROW(with([](TrainConfig& c) { c.clusters = 0; }).Validate(), std::invalid_argument);
  EXPECT_THROW(with([](TrainConfig& c) { c.epochs = -1; }).Validate(), std::invalid_argument);
  EXPECT_THROW(with([](TrainConfig& c) { c.learning_rate = 0.0; }).Validate(),
               std::invalid_argument);
  EXPECT_THROW(with([](TrainConfig& c) { c.learning_rate = std::nan(""); }).Validate(),
               std::invalid_argument);
  EXPECT_THROW(with([](TrainConfig& c) { c.slope = -1.0; }).Validate(), std::invalid_argument);
  EXPECT_THROW(with([](TrainConfig& c) { c.least_squares_every = -5; }).Validate(),
               std::invalid_argument);
  EXPECT_NO_THROW(TrainConfig{}.Validate());
  // Below MinSlope(3) ≈ 2.58 a cluster never fires: rejected once the input count is known.
  EXPECT_THROW(TrainLcnn(d, Dataset{}, with([](TrainConfig& c) { c.slope = 2.0; })),
               std::invalid_argument);
  EXPECT_THROW(TrainLcnn(d, Dataset{}, with([](TrainConfig& c) { c.clusters = 0; })),
               std::invalid_argument);
}

TEST(Trainer, MeanSquaredErrorInPhysicalUnits) {
  LcnnModel model;
  model.net = Lcnn(LcnnShape{2, 1, 6.0});  // all weights zero: predicts out_offset everywhere
  model.scaling.in_offset = Eigen::Vector2d::Zero();
  model.scaling.in_scale = Eigen::Vector2d::Ones();
  model.scaling.out_offset = 1.5;
  model.scaling.out_scale = 4.0;
  Dataset d;
  d.x = Eigen::MatrixXd::Zero(3, 2);
  d.y = Eigen::Vector3d(1.5, 2.5, -0.5);
  EXPECT_DOUBLE_EQ(MeanSquaredError(model, d), (0.0 + 1.0 + 4.0) / 3.0);
  d.x = Eigen::MatrixXd::Zero(3, 3);
  EXPECT_THROW(MeanSquaredError(model, d), std::invalid_argument);
}

TEST(Dataset, SplitSizesAndDisjointness) {
  const Dataset all = NumberedRows(1000);
  const DatasetSplit split = SplitDataset(all, 0.2, 42);
  EXPECT_EQ(split.train.rows(), 800u);
  EXPECT_EQ(split.test.rows(), 200u);
  std::vector<int> ids = Ids(split.train);
  const std::vector<int> test_ids = Ids(split.test);
  ids.insert(ids.end(), test_ids.begin(), test_ids.end());
  std::sort(ids.begin(), ids.end());
  for (int r = 0; r < 1000; ++r) ASSERT_EQ(ids[static_cast<std::size_t>(r)], r);  // a partition
  // Shuffled, not the first 800 rows.
  const std::vector<int> train_ids = Ids(split.train);
  EXPECT_FALSE(std::is_sorted(train_ids.begin(), train_ids.end()));
  EXPECT_LT(*std::min_element(test_ids.begin(), test_ids.end()), 100);

  EXPECT_EQ(Ids(SplitDataset(all, 0.2, 42).test), test_ids);  // same seed, same split
  EXPECT_NE(Ids(SplitDataset(all, 0.2, 43).test), test_ids);  // another seed, another one
  EXPECT_EQ(SplitDataset(all, 0.0, 1).test.rows(), 0u);
  EXPECT_EQ(SplitDataset(all, 1.0, 1).train.rows(), 0u);
  EXPECT_EQ(SplitDataset(NumberedRows(7), 0.3, 1).test.rows(), 2u);  // rounded: 2.1 → 2
  EXPECT_THROW(SplitDataset(all, -0.1, 1), std::invalid_argument);
  EXPECT_THROW(SplitDataset(all, 1.5, 1), std::invalid_argument);
  EXPECT_THROW(SplitDataset(all, std::nan(""), 1), std::invalid_argument);
}

TEST(Dataset, SplitIsUniform) {
  // Each row lands in the test set with probability 0.2: over 200 seeds, row counts stay near 40.
  const Dataset all = NumberedRows(50);
  std::vector<int> hits(50, 0);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    for (int id : Ids(SplitDataset(all, 0.2, seed).test)) ++hits[static_cast<std::size_t>(id)];
  }
  for (int h : hits) {
    EXPECT_GT(h, 15);
    EXPECT_LT(h, 70);
  }
}

TEST(Dataset, SubsetRowsIsANestedSeededSample) {
  const Dataset all = NumberedRows(500);
  const Dataset small = SubsetRows(all, 100, 7);
  const Dataset large = SubsetRows(all, 300, 7);
  EXPECT_EQ(small.rows(), 100u);
  EXPECT_EQ(large.rows(), 300u);
  const std::vector<int> small_ids = Ids(small), large_ids = Ids(large);
  EXPECT_EQ(std::set<int>(large_ids.begin(), large_ids.end()).size(), 300u);  // no repeats
  // The first rows of one shuffle: the smaller sample is a prefix of the larger one.
  EXPECT_TRUE(std::equal(small_ids.begin(), small_ids.end(), large_ids.begin()));
  EXPECT_NE(Ids(SubsetRows(all, 100, 8)), small_ids);
  EXPECT_EQ(SubsetRows(all, 0, 7).rows(), 0u);
  EXPECT_EQ(SubsetRows(all, 500, 7).rows(), 500u);
  EXPECT_THROW(SubsetRows(all, 501, 7), std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
