// `hexapod train`: fit an LCNN to one joint's (or every joint's) recorded PID torques.

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "api/lcnn_codec.hpp"
#include "server/cli/command.hpp"
#include "server/cli/data_file.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/picture.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/run_record.hpp"
#include "server/plot/plot.hpp"
#include "sim/experiments/parallel.hpp"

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

struct JointJob {
  int joint = 0;
  std::string model_path, curve_path;
  DatasetSplit split;
  TrainResult result;
};

std::string CurveCsv(const TrainResult& r) {
  std::string s = "epoch,train_mse,test_mse\n";
  for (std::size_t e = 0; e < r.train_curve.size(); ++e) {
    s += std::to_string(e + 1) + ',' + std::to_string(r.train_curve[e]) + ',' +
         (e < r.test_curve.size() ? std::to_string(r.test_curve[e]) : std::string()) + '\n';
  }
  return s;
}

void DrawJoint(const std::string& path, const JointJob& job) {
  plot::Series train{"train", {}, {}}, test{"test", {}, {}};
  for (std::size_t e = 0; e < job.result.train_curve.size(); ++e) {
    train.x.push_back(static_cast<double>(e + 1));
    train.y.push_back(job.result.train_curve[e]);
    if (e < job.result.test_curve.size()) {
      test.x.push_back(static_cast<double>(e + 1));
      test.y.push_back(job.result.test_curve[e]);
    }
  }
  plot::Series scatter{"test rows", {}, {}, "points pt 7 ps 0.4"},
      diagonal{"predicted = PID", {}, {}};
  const Dataset& t = job.split.test.rows() > 0 ? job.split.test : job.split.train;
  double lo = 0.0, hi = 0.0;
  for (Eigen::Index i = 0; i < t.x.rows(); ++i) {
    const Eigen::VectorXd x = t.x.row(i).transpose();
    scatter.x.push_back(t.y[i]);
    scatter.y.push_back(job.result.model.Predict(x.data()));
    lo = std::min(lo, t.y[i]);
    hi = std::max(hi, t.y[i]);
  }
  diagonal.x = {lo, hi};
  diagonal.y = {lo, hi};
  plot::WriteLinePlots(path, "LCNN for " + JointName(job.joint),
                       {{"training curve", "epoch", "MSE (N m)^2", {train, test}, true},
                        {"test set: predicted vs PID torque",
                         "PID torque (N m)",
                         "LCNN torque (N m)",
                         {scatter, diagonal}}});
}

void DrawSummary(const std::string& path, const std::vector<JointJob>& jobs) {
  plot::Series train{"train", {}, {}, "points pt 7"}, test{"test", {}, {}, "points pt 5"};
  for (const auto& j : jobs) {
    train.x.push_back(j.joint);
    train.y.push_back(j.result.train_mse);
    test.x.push_back(j.joint);
    test.y.push_back(j.result.test_mse);
  }
  plot::WriteLinePlots(path, "LCNN per joint (joint index = leg * 3 + {hip1, hip2, knee})",
                       {{"final error", "joint index", "MSE (N m)^2", {train, test}, true}});
}

int RunTrain(const TrainOptions& o) {
  std::vector<JointJob> jobs;
  std::vector<CsvTable> tables;
  std::string sha;  // one digest per data file, comma-separated
  TrainConfig config;
  try {
    config.clusters = o.clusters;
    config.epochs = o.epochs;
    config.seed = o.seed;
    config.learning_rate = o.learning_rate;
    config.Validate();
    if (!(o.test_fraction >= 0.0 && o.test_fraction < 1.0)) {
      throw std::invalid_argument("--test-fraction must be in [0, 1)");
    }
    const std::vector<int> joints = ParseJointSelector(o.joint);
    for (const auto& path : o.data) {
      tables.push_back(ReadNumericCsv(path));
      sha += (sha.empty() ? "" : ",") + Sha256OfFile(path);
    }
    if (joints.size() > 1) std::filesystem::create_directories(o.out);
    for (int j : joints) {
      JointJob job;
      job.joint = j;
      const std::string stem = joints.size() > 1
                                   ? (std::filesystem::path(o.out) / JointName(j)).string()
                                   : std::filesystem::path(o.out).replace_extension().string();
      job.model_path = joints.size() > 1 ? stem + ".json" : o.out;
      job.curve_path = stem + ".curve.csv";
      job.split = SplitDataset(JointDataset(tables, j, o.inputs), o.test_fraction, o.seed);
      jobs.push_back(std::move(job));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod train: %s\n", e.what());
    return kExitBadInput;
  }

  // Every joint trains on one core; the bar counts epochs over all of them.
  std::vector<std::atomic<std::size_t>> epochs_done(jobs.size());
  ProgressBar bar("train", static_cast<double>(jobs.size()) * o.epochs, "epochs");
  ParallelFor(
      jobs.size(), jobs.size() > 1 ? o.workers : 1,
      [&](std::size_t i) {
        jobs[i].result =
            TrainLcnn(jobs[i].split.train, jobs[i].split.test, config,
                      [&, i](std::size_t done, std::size_t) { epochs_done[i] = done; });
        epochs_done[i] = static_cast<std::size_t>(o.epochs);
      },
      [&](std::size_t, std::size_t) {
        std::size_t sum = 0;
        for (const auto& e : epochs_done) sum += e;
        bar.Update(static_cast<double>(sum));
      });
  bar.Finish();

  nlohmann::json summary = {{"run", RunRecord("train", {{"data", o.data},
                                                        {"data_sha256", sha},
                                                        {"clusters", o.clusters},
                                                        {"epochs", o.epochs},
                                                        {"inputs", o.inputs},
                                                        {"seed", o.seed},
                                                        {"test_fraction", o.test_fraction},
                                                        {"learning_rate", o.learning_rate}})}};
  std::printf("%-10s %12s %12s  %s\n", "joint", "train_mse", "test_mse", "model");
  for (auto& job : jobs) {
    LcnnModel& m = job.result.model;
    m.joint = JointName(job.joint);
    m.provenance.data_sha256 = sha;
    m.provenance.created_by = BuildIdentity();
    api::SaveLcnnModel(m, job.model_path);
    PendingFile curve(job.curve_path);
    curve.stream() << CurveCsv(job.result);
    curve.Commit();
    std::printf("%-10s %12.5f %12.5f  %s\n", m.joint.c_str(), job.result.train_mse,
                job.result.test_mse, job.model_path.c_str());
    summary["joints"][m.joint] = {{"train_mse", job.result.train_mse},
                                  {"test_mse", job.result.test_mse},
                                  {"train_rows", job.split.train.rows()},
                                  {"test_rows", job.split.test.rows()},
                                  {"model", job.model_path},
                                  {"curve", job.curve_path}};
  }
  if (jobs.size() == 1) {
    summary["train_mse"] = jobs[0].result.train_mse;
    summary["test_mse"] = jobs[0].result.test_mse;
  }
  if (!o.json.empty()) {
    PendingFile json(o.json);
    json.stream() << summary.dump(2) << '\n';
    json.Commit();
  }
  return WriteOptionalPicture("train", o.picture, [&] {
    jobs.size() == 1 ? DrawJoint(o.picture, jobs[0]) : DrawSummary(o.picture, jobs);
  });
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
