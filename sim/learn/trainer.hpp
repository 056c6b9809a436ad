#pragma once
// Supervised training of an LCNN on (inputs, torque) rows: split, scaling, initialisation,
// Adam on the mean squared error (notes/lcnn.md's recipe).

#include <cstdint>
#include <vector>

#include "sim/learn/lcnn.hpp"
#include "sim/model/progress.hpp"

namespace hexapod {

struct Dataset {
  Eigen::MatrixXd x;  ///< rows × n, physical units
  Eigen::VectorXd y;  ///< torque (N·m)
  std::size_t rows() const { return static_cast<std::size_t>(y.size()); }
};

/// Random split (seeded): about `test_fraction` of the rows go to the test set.
struct DatasetSplit {
  Dataset train, test;
};
DatasetSplit SplitDataset(const Dataset& all, double test_fraction, std::uint64_t seed);
/// First `rows` rows of a seeded shuffle (for the training-set-size studies).
Dataset SubsetRows(const Dataset& all, std::size_t rows, std::uint64_t seed);

struct TrainConfig {
  int clusters = 16;
  double slope = 6.0;
  int epochs = 5000;
  double learning_rate = 0.005;  ///< Adam step on scaled data
  std::uint64_t seed = 1;
  /// Re-solve the output weights v by least squares every this many epochs (0: never).
  int least_squares_every = 250;
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

struct TrainResult {
  LcnnModel model;                  ///< provenance filled except data_sha256 and created_by
  std::vector<double> train_curve;  ///< train MSE (N·m²) after each epoch
  std::vector<double> test_curve;  ///< test MSE (N·m²) after each epoch (empty without test rows)
  double train_mse = 0.0, test_mse = 0.0;
};

/// Trains one network. Deterministic: same data, config and seed → same weights bit-for-bit.
/// Progress reports epochs done / epochs. Throws std::invalid_argument on bad data (no rows,
/// non-finite values, inconsistent sizes). Cancelled: returns what it has so far.
TrainResult TrainLcnn(const Dataset& train, const Dataset& test, const TrainConfig& config,
                      const ProgressFn& progress = {}, const CancelToken* cancel = nullptr);

/// Mean squared error (N·m²) of a model on a dataset.
double MeanSquaredError(const LcnnModel& model, const Dataset& data);

}  // namespace hexapod
