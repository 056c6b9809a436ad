// The train and study kinds, and the LCNN training core they share with the CLI.

#include "server/jobs/lcnn_jobs.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

#include "api/lcnn_codec.hpp"
#include "server/cli/data_file.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/run_record.hpp"
#include "server/jobs/kinds.hpp"
#include "server/plot/plot.hpp"
#include "sim/experiments/parallel.hpp"
#include "sim/model/robot_spec.hpp"

namespace hexapod::jobs {

using nlohmann::json;

namespace {

std::string CurveCsv(const TrainResult& r) {
  std::string s = "epoch,train_mse,test_mse\n";
  for (std::size_t e = 0; e < r.train_curve.size(); ++e) {
    s += std::to_string(e + 1) + ',' + std::to_string(r.train_curve[e]) + ',' +
         (e < r.test_curve.size() ? std::to_string(r.test_curve[e]) : std::string()) + '\n';
  }
  return s;
}

// The rows the scatter shows: the test set's, or the training set's when nothing was held out.
const Dataset& ScatterRows(const JointTraining& job) {
  return job.split.test.rows() > 0 ? job.split.test : job.split.train;
}

// (PID torque, LCNN torque) per scatter row.
std::vector<std::pair<double, double>> Predictions(const JointTraining& job) {
  const Dataset& t = ScatterRows(job);
  std::vector<std::pair<double, double>> out;
  out.reserve(static_cast<std::size_t>(t.x.rows()));
  for (Eigen::Index i = 0; i < t.x.rows(); ++i) {
    const Eigen::VectorXd x = t.x.row(i).transpose();
    out.emplace_back(t.y[i], job.result.model.Predict(x.data()));
  }
  return out;
}

std::string PredictionsCsv(const JointTraining& job) {
  std::string s = "pid_torque_nm,lcnn_torque_nm\n";
  char line[64];
  for (const auto& [pid, lcnn] : Predictions(job)) {
    std::snprintf(line, sizeof line, "%.9g,%.9g\n", pid, lcnn);
    s += line;
  }
  return s;
}

void DrawJoint(const std::string& path, const JointTraining& job) {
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
  double lo = 0.0, hi = 0.0;
  for (const auto& [pid, lcnn] : Predictions(job)) {
    scatter.x.push_back(pid);
    scatter.y.push_back(lcnn);
    lo = std::min(lo, pid);
    hi = std::max(hi, pid);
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

void DrawSummary(const std::string& path, const std::vector<JointTraining>& jobs) {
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

struct Stats {
  double mean = 0.0, std = 0.0;
};

Stats StatsOf(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.std += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(s.std / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

}  // namespace

// --- train
// ----------------------------------------------------------------------------------------

void TrainSetup::Validate() const {
  config.Validate();
  if (!(test_fraction >= 0.0 && test_fraction < 1.0)) {
    throw std::invalid_argument("--test-fraction must be in [0, 1)");
  }
}

std::vector<JointTraining> PrepareTraining(const TrainSetup& setup, std::string& sha256) {
  std::vector<cli::CsvTable> tables;
  sha256.clear();
  for (const auto& path : setup.files) {
    tables.push_back(cli::ReadNumericCsv(path));
    if (!sha256.empty()) sha256 += ',';
    sha256 += cli::Sha256OfFile(path);
  }
  std::vector<JointTraining> trainings;
  for (int j : setup.joints) {
    JointTraining t;
    t.joint = j;
    t.split = SplitDataset(cli::JointDataset(tables, j, setup.inputs), setup.test_fraction,
                           setup.config.seed);
    trainings.push_back(std::move(t));
  }
  return trainings;
}

bool TrainJoints(std::vector<JointTraining>& trainings, const TrainSetup& setup, int workers,
                 const ProgressFn& progress, const CancelToken* cancel) {
  // Every joint trains on one core; progress counts epochs over all of them.
  const auto epochs = static_cast<std::size_t>(setup.config.epochs);
  std::vector<std::atomic<std::size_t>> epochs_done(trainings.size());
  const std::size_t total = trainings.size() * epochs;
  const bool all = ParallelFor(
      trainings.size(), trainings.size() > 1 ? workers : 1,
      [&](std::size_t i) {
        trainings[i].result = TrainLcnn(
            trainings[i].split.train, trainings[i].split.test, setup.config,
            [&, i](std::size_t done, std::size_t) { epochs_done[i] = done; }, cancel);
        epochs_done[i] = epochs;
      },
      [&](std::size_t, std::size_t) {
        std::size_t sum = 0;
        for (const auto& e : epochs_done) sum += e;
        if (progress) progress(sum, total);
      },
      cancel);
  return all && !(cancel != nullptr && cancel->load());
}

json SaveTraining(std::vector<JointTraining>& trainings, const TrainSetup& setup,
                  const std::string& sha256) {
  json summary = {
      {"run", cli::RunRecord("train", {{"data", setup.data},
                                       {"data_sha256", sha256},
                                       {"clusters", setup.config.clusters},
                                       {"epochs", setup.config.epochs},
                                       {"inputs", setup.inputs},
                                       {"seed", setup.config.seed},
                                       {"test_fraction", setup.test_fraction},
                                       {"learning_rate", setup.config.learning_rate}})}};
  for (auto& t : trainings) {
    LcnnModel& m = t.result.model;
    m.joint = JointName(t.joint);
    m.provenance.data_sha256 = sha256;
    m.provenance.created_by = cli::BuildIdentity();
    api::SaveLcnnModel(m, t.model_path);
    cli::PendingFile curve(t.curve_path);
    curve.stream() << CurveCsv(t.result);
    curve.Commit();
    cli::PendingFile predictions(t.predictions_path);
    predictions.stream() << PredictionsCsv(t);
    predictions.Commit();
    summary["joints"][m.joint] = {{"train_mse", t.result.train_mse},
                                  {"test_mse", t.result.test_mse},
                                  {"train_rows", t.split.train.rows()},
                                  {"test_rows", t.split.test.rows()},
                                  {"model", t.model_name},
                                  {"curve", t.curve_name},
                                  {"predictions", t.predictions_name},
                                  {"predictions_rows", t.split.test.rows() > 0 ? "test" : "train"}};
  }
  if (trainings.size() == 1) {
    summary["train_mse"] = trainings[0].result.train_mse;
    summary["test_mse"] = trainings[0].result.test_mse;
  }
  return summary;
}

void DrawTraining(const std::string& path, const std::vector<JointTraining>& trainings) {
  trainings.size() == 1 ? DrawJoint(path, trainings[0]) : DrawSummary(path, trainings);
}

namespace {

// `resolve_references` false (checking without a resolver): the data files are left alone.
TrainSetup TrainSetupFromJson(const json& spec, const Resolver& resolve,
                              bool resolve_references = true) {
  TrainSetup s;
  s.config.clusters = spec.at("clusters").get<int>();
  s.config.epochs = spec.at("epochs").get<int>();
  s.config.seed = spec.at("seed").get<std::uint64_t>();
  s.config.learning_rate = spec.at("learning_rate").get<double>();
  s.inputs = spec.at("inputs").get<int>();
  s.test_fraction = spec.at("test_fraction").get<double>();
  s.joints = InputCheck("joint", [&] { return SelectJoints(spec.at("joint").get<std::string>()); });
  s.data = spec.at("data").get<std::vector<std::string>>();
  for (std::size_t i = 0; i < s.data.size() && resolve_references; ++i) {
    s.files.push_back(
        ResolveReference(resolve, s.data[i], "data", "data/" + std::to_string(i)).string());
  }
  InputCheck("", [&] { s.Validate(); });
  return s;
}

}  // namespace

void CheckTrainJob(const json& spec, const Resolver& resolve) {
  TrainSetupFromJson(spec, resolve, static_cast<bool>(resolve));
}

json RunTrainJob(const json& spec, JobRun& run) {
  const TrainSetup setup = TrainSetupFromJson(spec, run.ctx().resolve);
  std::string sha;
  std::vector<JointTraining> trainings =
      InputCheck("data", [&] { return PrepareTraining(setup, sha); });
  for (auto& t : trainings) {
    t.model_name = JointName(t.joint) + ".json";
    t.curve_name = JointName(t.joint) + ".curve.csv";
    t.predictions_name = JointName(t.joint) + ".predictions.csv";
    t.model_path = run.Path(t.model_name);
    t.curve_path = run.Path(t.curve_name);
    t.predictions_path = run.Path(t.predictions_name);
  }
  const bool done =
      TrainJoints(trainings, setup, run.workers(), CountProgress(run, "epochs"), run.ctx().cancel);
  run.CheckCancel();
  if (!done) throw JobCancelled();
  json summary = SaveTraining(trainings, setup, sha);
  for (const auto& t : trainings) {
    run.AddArtifact(t.model_name, "application/json", "model");
    run.AddArtifact(t.curve_name, "text/csv", "data");
    run.AddArtifact(t.predictions_name, "text/csv", "data");
  }
  if (spec.at("picture").get<bool>()) {
    run.DrawPicture("train.png", [&](const std::string& path) { DrawTraining(path, trainings); });
  }
  return summary;
}

// --- studies
// --------------------------------------------------------------------------------------

void StudySetup::Validate() const {
  if (seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
  TrainConfig probe;
  probe.epochs = epochs;
  probe.clusters = fixed_clusters;
  probe.Validate();
}

void StudySetup::CheckRows(const Dataset& rows_of) const {
  const double train_available =
      std::floor(static_cast<double>(rows_of.rows()) * (1.0 - test_fraction));
  for (int s : settings) {
    const int rows = kind == "clusters" ? train_rows : s;
    if (rows > train_available) {
      throw std::invalid_argument(std::to_string(rows) + " training rows asked for, the data has " +
                                  std::to_string(static_cast<long>(train_available)) +
                                  " after the test split");
    }
  }
}

json RunLcnnStudy(const StudySetup& setup, const Dataset& data, const std::string& sha256,
                  int workers, const ProgressFn& progress, const CancelToken* cancel) {
  // One training per (setting, seed); each is a pure function of both.
  const auto seeds = static_cast<std::size_t>(setup.seeds);
  const std::size_t runs = setup.settings.size() * seeds;
  std::vector<double> train_mse(runs), test_mse(runs);
  const bool all = ParallelFor(
      runs, workers,
      [&](std::size_t i) {
        const int setting = setup.settings[i / seeds];
        const auto seed = static_cast<std::uint64_t>(i % seeds + 1);
        const DatasetSplit split = SplitDataset(data, setup.test_fraction, seed);
        TrainConfig config;
        config.epochs = setup.epochs;
        config.seed = seed;
        config.clusters = setup.kind == "clusters" ? setting : setup.fixed_clusters;
        const auto rows =
            static_cast<std::size_t>(setup.kind == "clusters" ? setup.train_rows : setting);
        const TrainResult r =
            TrainLcnn(SubsetRows(split.train, rows, seed), split.test, config, {}, cancel);
        train_mse[i] = r.train_mse;
        test_mse[i] = r.test_mse;
      },
      progress, cancel);
  if (!all || (cancel != nullptr && cancel->load())) return nullptr;

  const char* label = setup.kind == "clusters" ? "clusters" : "train_rows";
  json doc = {
      {"study", setup.kind},
      {"run", cli::RunRecord("study " + setup.kind, {{"data", setup.data},
                                                     {"data_sha256", sha256},
                                                     {"joint", setup.joint_name},
                                                     {"seeds", setup.seeds},
                                                     {"epochs", setup.epochs},
                                                     {"inputs", setup.inputs},
                                                     {"test_fraction", setup.test_fraction}})},
      {"results", json::array()}};
  if (setup.kind == "clusters") {
    doc["run"]["train_rows"] = setup.train_rows;
  } else {
    doc["run"]["clusters"] = setup.fixed_clusters;
  }
  for (std::size_t s = 0; s < setup.settings.size(); ++s) {
    const auto first = static_cast<std::ptrdiff_t>(s * seeds);
    const auto n = static_cast<std::ptrdiff_t>(seeds);
    const std::vector<double> tr(train_mse.begin() + first, train_mse.begin() + first + n);
    const std::vector<double> te(test_mse.begin() + first, test_mse.begin() + first + n);
    const Stats a = StatsOf(tr), b = StatsOf(te);
    doc["results"].push_back({{label, setup.settings[s]},
                              {"train_mse_mean", a.mean},
                              {"train_mse_std", a.std},
                              {"test_mse_mean", b.mean},
                              {"test_mse_std", b.std},
                              {"train_mse", tr},
                              {"test_mse", te}});
  }
  return doc;
}

json NormalizeStudyJob(const json& spec) {
  // The defaults of "clusters" depend on the study; the other study's fields are dropped.
  json s = WithDefaults(spec, "job_study");
  if (s.at("study") == "clusters") {
    s.erase("sizes");
    if (!s.contains("clusters")) s["clusters"] = {8, 12, 16, 20};
  } else {
    s.erase("train_rows");
    if (!s.contains("clusters")) s["clusters"] = 16;
  }
  return s;
}

namespace {

StudySetup StudySetupFromJson(const json& spec) {
  StudySetup s;
  s.kind = spec.at("study").get<std::string>();
  s.joint_name = spec.at("joint").get<std::string>();
  s.joint = *ParseJointName(s.joint_name);  // the schema allows joint names only
  if (s.kind == "clusters") {
    s.settings = spec.at("clusters").get<std::vector<int>>();
    s.train_rows = spec.at("train_rows").get<int>();
  } else {
    s.settings = spec.at("sizes").get<std::vector<int>>();
    s.fixed_clusters = spec.at("clusters").get<int>();
  }
  s.seeds = spec.at("seeds").get<int>();
  s.epochs = spec.at("epochs").get<int>();
  s.inputs = spec.at("inputs").get<int>();
  s.test_fraction = spec.at("test_fraction").get<double>();
  s.data = spec.at("data").get<std::string>();
  InputCheck("", [&] { s.Validate(); });
  return s;
}

}  // namespace

void CheckStudyJob(const json& spec, const Resolver& resolve) {
  StudySetupFromJson(spec);
  if (resolve) ResolveReference(resolve, spec.at("data").get<std::string>(), "data", "data");
}

json RunStudyJob(const json& spec, JobRun& run) {
  const StudySetup setup = StudySetupFromJson(spec);
  const std::string file = ResolveReference(run.ctx().resolve, setup.data, "data", "data").string();
  std::string sha;
  const Dataset data = InputCheck("data", [&] {
    Dataset d = cli::JointDataset(cli::ReadNumericCsv(file), setup.joint, setup.inputs);
    sha = cli::Sha256OfFile(file);
    setup.CheckRows(d);
    return d;
  });
  json doc = RunLcnnStudy(setup, data, sha, run.workers(), CountProgress(run, "trainings"),
                          run.ctx().cancel);
  run.CheckCancel();
  if (doc.is_null()) throw JobCancelled();
  return doc;
}

}  // namespace hexapod::jobs
