#pragma once
// LCNN training and the LCNN studies (SPEC §6): the core shared by `hexapod train`, `hexapod
// study` and their jobs.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/learn/trainer.hpp"
#include "sim/model/progress.hpp"

namespace hexapod::jobs {

// --- train
// ----------------------------------------------------------------------------------------

/// A training run: which joints, on which recordings, how.
struct TrainSetup {
  TrainConfig config;
  int inputs = 6;
  double test_fraction = 0.2;
  std::vector<int> joints;         ///< one network each
  std::vector<std::string> data;   ///< the recordings as the user named them (run record)
  std::vector<std::string> files;  ///< the same, as readable paths
  /// Throws std::invalid_argument naming the option: the config, the test fraction.
  void Validate() const;
};

/// One joint's training, and where its model and curve go.
struct JointTraining {
  int joint = 0;
  std::string model_path, curve_path, predictions_path;  ///< files to write
  std::string model_name, curve_name, predictions_name;  ///< how the summary names them
  DatasetSplit split;
  TrainResult result;
};

/// Reads the recordings and splits every joint's dataset. Throws std::invalid_argument for a file
/// that cannot be read or lacks a joint's columns. `sha256` gets one digest per file,
/// comma-separated. Paths and names are left for the caller.
std::vector<JointTraining> PrepareTraining(const TrainSetup& setup, std::string& sha256);

/// Trains every joint, one per worker (several joints) or on this thread (one). `progress` counts
/// epochs over all joints, on this thread. Returns false when cancelled (results incomplete).
bool TrainJoints(std::vector<JointTraining>& trainings, const TrainSetup& setup, int workers,
                 const ProgressFn& progress, const CancelToken* cancel);

/// Names each model after its joint with its provenance, writes models and curves, and returns
/// the summary document (`hexapod train --json`): "run", "joints" {name: train_mse, test_mse,
/// train_rows, test_rows, model, curve} and, for one joint, its train_mse and test_mse.
nlohmann::json SaveTraining(std::vector<JointTraining>& trainings, const TrainSetup& setup,
                            const std::string& sha256);

/// PNG: one joint's training curve and predicted-vs-PID scatter, or every joint's final errors.
void DrawTraining(const std::string& path, const std::vector<JointTraining>& trainings);

// --- studies
// --------------------------------------------------------------------------------------

/// An LCNN study: one training per (setting, seed), seeds 1 … seeds.
struct StudySetup {
  std::string kind;  ///< "clusters" (settings are cluster counts) or "trainsize" (training rows)
  int joint = 0;
  std::string joint_name;
  std::vector<int> settings;
  int seeds = 10;
  int train_rows = 1000;    ///< clusters study
  int fixed_clusters = 16;  ///< trainsize study
  int epochs = 1000;
  int inputs = 6;
  double test_fraction = 0.2;
  std::string data;  ///< the recording as the user named it (run record)
  /// Throws std::invalid_argument: seeds, epochs, cluster count.
  void Validate() const;
  /// Throws std::invalid_argument when a setting asks for more training rows than `rows_of` has
  /// after the test split.
  void CheckRows(const Dataset& rows_of) const;
};

/// Runs every training (in parallel, deterministic) and returns the study document (`hexapod
/// study --json`): "study", "run" and "results" (one per setting: the setting, train/test MSE
/// mean and std, and every seed's train_mse and test_mse). Null when cancelled.
nlohmann::json RunLcnnStudy(const StudySetup& setup, const Dataset& data, const std::string& sha256,
                            int workers, const ProgressFn& progress, const CancelToken* cancel);

}  // namespace hexapod::jobs
