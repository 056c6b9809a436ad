// `hexapod train`: fit an LCNN to one joint's (or every joint's) recorded PID torques.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "server/cli/command.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/progress.hpp"
#include "server/jobs/lcnn_jobs.hpp"
#include "sim/model/robot_spec.hpp"

namespace hexapod::cli {
namespace {

struct TrainOptions {
  std::vector<std::string> data;
  std::string joint;
  int clusters = 16;
  int epochs = 5000;
  int inputs = 6;
  std::uint64_t seed = 1;
  double test_fraction = 0.2;
  double learning_rate = TrainConfig{}.learning_rate;
  int workers = 0;
  std::string out;
  std::string json;
  std::string picture;
};

int RunTrain(const TrainOptions& o) {
  jobs::TrainSetup setup;
  std::vector<jobs::JointTraining> trainings;
  std::string sha;  // one digest per data file, comma-separated
  try {
    setup.config.clusters = o.clusters;
    setup.config.epochs = o.epochs;
    setup.config.seed = o.seed;
    setup.config.learning_rate = o.learning_rate;
    setup.inputs = o.inputs;
    setup.test_fraction = o.test_fraction;
    setup.Validate();
    setup.joints = ParseJointSelector(o.joint);
    setup.data = setup.files = o.data;
    trainings = jobs::PrepareTraining(setup, sha);
    // One joint: the model at --out; several: JOINT.json in the --out directory.
    const bool several = trainings.size() > 1;
    if (several) std::filesystem::create_directories(o.out);
    for (auto& t : trainings) {
      const std::string stem = several
                                   ? (std::filesystem::path(o.out) / JointName(t.joint)).string()
                                   : std::filesystem::path(o.out).replace_extension().string();
      t.model_path = t.model_name = several ? stem + ".json" : o.out;
      t.curve_path = t.curve_name = stem + ".curve.csv";
      t.predictions_path = t.predictions_name = stem + ".predictions.csv";
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod train: %s\n", e.what());
    return kExitBadInput;
  }

  ProgressBar bar("train", static_cast<double>(trainings.size()) * o.epochs, "epochs");
  jobs::TrainJoints(
      trainings, setup, o.workers,
      [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); }, nullptr);
  bar.Finish();

  const nlohmann::json summary = jobs::SaveTraining(trainings, setup, sha);
  std::printf("%-10s %12s %12s  %s\n", "joint", "train_mse", "test_mse", "model");
  for (const auto& t : trainings) {
    std::printf("%-10s %12.5f %12.5f  %s\n", t.result.model.joint.c_str(), t.result.train_mse,
                t.result.test_mse, t.model_path.c_str());
  }
  if (!o.json.empty()) {
    PendingFile json(o.json);
    json.stream() << summary.dump(2) << '\n';
    json.Commit();
  }
  return WriteOptionalPicture("train", o.picture,
                              [&] { jobs::DrawTraining(o.picture, trainings); });
}

}  // namespace

Command AddTrainCommand(CLI::App& root) {
  auto o = std::make_shared<TrainOptions>();
  CLI::App* app =
      root.add_subcommand("train", "Train LCNN joint controllers on recorded PID torques");
  app->add_option("--data", o->data, "CSV from hexapod record (several: their rows together)")
      ->required();
  app->add_option("--joint", o->joint, "leg1.hip1, legN.* or all")->required();
  app->add_option("--clusters", o->clusters, "Local clusters m")->capture_default_str();
  app->add_option("--epochs", o->epochs, "Training epochs")->capture_default_str();
  app->add_option("--inputs", o->inputs, "6 (angles, foot force) or 9 (+ joint rates)")
      ->capture_default_str()
      ->check(CLI::IsMember({6, 9}));
  app->add_option("--seed", o->seed, "Seed of the split and the initial weights")
      ->capture_default_str();
  app->add_option("--test-fraction", o->test_fraction, "Share of rows held out")
      ->capture_default_str();
  app->add_option("--learning-rate", o->learning_rate, "Adam step on scaled data")
      ->capture_default_str();
  app->add_option("--workers", o->workers, "Threads for several joints (0: one per core)")
      ->capture_default_str();
  app->add_option("--out", o->out, "Model file (one joint) or directory (several)")->required();
  app->add_option("--json", o->json, "Summary JSON");
  app->add_option("--picture", o->picture, "PNG: training curve and predicted-vs-PID scatter");
  return {app, [o] { return RunTrain(*o); }};
}

}  // namespace hexapod::cli
