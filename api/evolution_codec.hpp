#pragma once
// Robot evolution on disk: the spec, optimiser state and checkpoint as JSON, the output files of
// a run (one LCNN model file per evolved joint, history.csv, summary.json), and one call that
// runs an evolution in a directory with checkpoints and resumption, for the CLI and the server's
// job runner alike.
//
// Directory layout (docs/evolution.md):
//   checkpoint.json          spec + optimiser state + history; rewritten atomically
//   models/legN.JOINT.json   the best robot's network per evolved joint (LCNN model files with
//                            an extra "evolution" object: seed, generations, fitness, ...)
//   history.csv              one row per round: generation, best, mean, evaluations,
//                            best_distance_m, best_fell, then the best robot's fitness per joint
//   summary.json             best fitness, distance walked, evaluations, wall time, seed, spec

#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "api/json_codec.hpp"
#include "sim/experiments/robot_evolution.hpp"

namespace hexapod::api {

inline constexpr const char* kEvolutionCheckpointFormat = "hexapod-evolution-checkpoint";
inline constexpr int kEvolutionCheckpointVersion = 1;

/// Non-finite numbers become the strings "inf", "-inf", "nan" (JSON has no such numbers);
/// finite ones are written with round-trip precision, so states come back bit for bit.
nlohmann::json ToJson(const OptimizerState& state);
OptimizerState OptimizerStateFromJson(const nlohmann::json& j);

/// The spec with its starting networks (as LCNN model documents) and the scenario's preset,
/// start pose, stand time, time step, physics seed, gait and terrain (other scenario fields are
/// the defaults). A custom score function cannot be written: a spec that has one is refused.
nlohmann::json ToJson(const RobotEvolutionSpec& spec);
/// Throws CodecError naming the JSON path.
RobotEvolutionSpec RobotEvolutionSpecFromJson(const nlohmann::json& j);
/// The spec without the starting weights (which joints started from a model), for summaries.
nlohmann::json SpecSummaryJson(const RobotEvolutionSpec& spec);

nlohmann::json ToJson(const RobotTrial& trial, const std::vector<int>& joints);
nlohmann::json ToJson(const GenerationRecord& record);

/// A checkpoint file's contents.
struct EvolutionCheckpointFile {
  RobotEvolutionSpec spec;
  RobotEvolutionCheckpoint checkpoint;
  double wall_s = 0.0;  ///< wall-clock seconds spent up to this checkpoint (all sessions)
};
/// Writes atomically (PATH.partial, then rename).
void SaveEvolutionCheckpoint(const std::filesystem::path& path, const EvolutionCheckpointFile& f);
/// Throws CodecError naming the file and the JSON path of the problem.
EvolutionCheckpointFile LoadEvolutionCheckpoint(const std::filesystem::path& path);

/// Writes models/, history.csv and summary.json into `dir` (created if missing); returns the
/// paths written. `created_by` names the program for the models' provenance.
std::vector<std::filesystem::path> WriteEvolutionOutputs(const std::filesystem::path& dir,
                                                         const RobotEvolutionSpec& spec,
                                                         const RobotEvolutionResult& result,
                                                         double wall_s,
                                                         const std::string& created_by);

struct EvolutionDirectoryOptions {
  int workers = 0;  ///< 0: one per core
  std::function<void(const EvolutionProgress&)> progress;
  const CancelToken* cancel = nullptr;
  /// Continue from DIR/checkpoint.json: the run then uses the checkpoint's spec, with only
  /// `generations` taken from the spec passed in (to extend or finish a run).
  bool resume = false;
  std::string created_by;  ///< program and version, for the model files
  /// Where the candidates are simulated, made for the spec that runs (the checkpoint's when
  /// resuming); empty or returning null: `workers` threads.
  std::function<std::unique_ptr<BatchEvaluator>(const RobotEvolutionSpec&)> evaluator;
};

struct EvolutionDirectoryRun {
  RobotEvolutionSpec spec;  ///< the spec that ran (the checkpoint's when resuming)
  RobotEvolutionResult result;
  double wall_s = 0.0;  ///< including earlier sessions of a resumed run
  std::filesystem::path checkpoint;
  std::vector<std::filesystem::path> outputs;  ///< empty when cancelled
};

/// Runs RunRobotEvolution in `dir`: checkpoints to DIR/checkpoint.json every
/// spec.checkpoint_every rounds and when cancelled; when complete, writes the outputs. All
/// callbacks run on the calling thread. Throws std::invalid_argument (CodecError) for a bad spec
/// or an unreadable checkpoint, before any work.
EvolutionDirectoryRun RunEvolutionInDirectory(const RobotEvolutionSpec& spec,
                                              const std::filesystem::path& dir,
                                              const EvolutionDirectoryOptions& options);

}  // namespace hexapod::api
