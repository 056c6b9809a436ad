// `hexapod study clusters|trainsize`: the LCNN studies of SPEC §6 (error vs cluster count, error
// vs training-set size), mean and standard deviation over seeds.

#include <cmath>
#include <cstdio>
#include <memory>

#include "api/json_codec.hpp"
#include "server/cli/command.hpp"
#include "server/cli/data_file.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/ranges.hpp"
#include "server/cli/run_record.hpp"
#include "sim/experiments/parallel.hpp"

namespace hexapod::cli {
namespace {

struct StudyOptions {
  std::string kind;  // "clusters" or "trainsize"
  std::string data;
  std::string joint = "leg1.hip1";
  std::string clusters = "8,12,16,20";
  std::string sizes = "1000,2000,3000";
  int seeds = 10;
  int train_rows = 1000;
  int fixed_clusters = 16;
  int epochs = 1000;
  int inputs = 6;
  double test_fraction = 0.2;
  int workers = 0;
  std::string json;
};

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

int RunStudy(const StudyOptions& o) {
  std::vector<int> settings;
  Dataset data;
  std::string sha;
  int joint = 0;
  try {
    const auto j = ParseJointName(o.joint);
    if (!j) throw std::invalid_argument("--joint: unknown joint '" + o.joint + "'");
    joint = *j;
    for (double v : ParseNumberList(o.kind == "clusters" ? o.clusters : o.sizes,
                                    o.kind == "clusters" ? "--clusters" : "--sizes")) {
      if (v < 1 || v != std::floor(v)) {
        throw std::invalid_argument("settings must be positive integers, got " + std::to_string(v));
      }
      settings.push_back(static_cast<int>(v));
    }
    if (o.seeds < 1) throw std::invalid_argument("--seeds must be >= 1");
    TrainConfig probe;
    probe.epochs = o.epochs;
    probe.clusters = o.fixed_clusters;
    probe.Validate();
    data = JointDataset(ReadNumericCsv(o.data), joint, o.inputs);
    sha = Sha256OfFile(o.data);
    const double train_available =
        std::floor(static_cast<double>(data.rows()) * (1.0 - o.test_fraction));
    for (int s : settings) {
      const int rows = o.kind == "clusters" ? o.train_rows : s;
      if (rows > train_available) {
        throw std::invalid_argument(
            std::to_string(rows) + " training rows asked for, the data has " +
            std::to_string(static_cast<long>(train_available)) + " after the test split");
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod study: %s\n", e.what());
    return kExitBadInput;
  }

  // One training per (setting, seed); each is a pure function of both.
  const std::size_t runs = settings.size() * static_cast<std::size_t>(o.seeds);
  std::vector<double> train_mse(runs), test_mse(runs);
  ProgressBar bar("study", static_cast<double>(runs), "trainings");
  ParallelFor(
      runs, o.workers,
      [&](std::size_t i) {
        const int setting = settings[i / o.seeds];
        const auto seed = static_cast<std::uint64_t>(i % o.seeds + 1);
        const DatasetSplit split = SplitDataset(data, o.test_fraction, seed);
        TrainConfig config;
        config.epochs = o.epochs;
        config.seed = seed;
        config.clusters = o.kind == "clusters" ? setting : o.fixed_clusters;
        const auto rows = static_cast<std::size_t>(o.kind == "clusters" ? o.train_rows : setting);
        const TrainResult r = TrainLcnn(SubsetRows(split.train, rows, seed), split.test, config);
        train_mse[i] = r.train_mse;
        test_mse[i] = r.test_mse;
      },
      [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); });
  bar.Finish();

  const char* label = o.kind == "clusters" ? "clusters" : "train_rows";
  nlohmann::json doc = {{"study", o.kind},
                        {"run", RunRecord("study " + o.kind, {{"data", o.data},
                                                              {"data_sha256", sha},
                                                              {"joint", o.joint},
                                                              {"seeds", o.seeds},
                                                              {"epochs", o.epochs},
                                                              {"inputs", o.inputs},
                                                              {"test_fraction", o.test_fraction}})},
                        {"results", nlohmann::json::array()}};
  if (o.kind == "clusters") {
    doc["run"]["train_rows"] = o.train_rows;
  } else {
    doc["run"]["clusters"] = o.fixed_clusters;
  }
  std::printf("%-10s %14s %14s %14s %14s\n", label, "train mean", "train std", "test mean",
              "test std");
  for (std::size_t s = 0; s < settings.size(); ++s) {
    const auto first = s * static_cast<std::size_t>(o.seeds);
    const std::vector<double> tr(train_mse.begin() + first, train_mse.begin() + first + o.seeds);
    const std::vector<double> te(test_mse.begin() + first, test_mse.begin() + first + o.seeds);
    const Stats a = StatsOf(tr), b = StatsOf(te);
    std::printf("%-10d %14.5f %14.5f %14.5f %14.5f\n", settings[s], a.mean, a.std, b.mean, b.std);
    doc["results"].push_back({{label, settings[s]},
                              {"train_mse_mean", a.mean},
                              {"train_mse_std", a.std},
                              {"test_mse_mean", b.mean},
                              {"test_mse_std", b.std},
                              {"train_mse", tr},
                              {"test_mse", te}});
  }
  std::printf("errors in (N m)^2, %d seeds each\n", o.seeds);
  if (!o.json.empty()) {
    PendingFile out(o.json);
    out.stream() << doc.dump(2) << '\n';
    out.Commit();
  }
  return kExitOk;
}

CLI::App* AddStudy(CLI::App& parent, const char* name, const char* what,
                   const std::shared_ptr<StudyOptions>& o) {
  CLI::App* app = parent.add_subcommand(name, what);
  app->add_option("--data", o->data, "CSV from hexapod record")->required();
  app->add_option("--joint", o->joint, "Joint, e.g. leg1.hip1")->capture_default_str();
  app->add_option("--seeds", o->seeds, "Seeds per setting (1 … N)")->capture_default_str();
  app->add_option("--epochs", o->epochs, "Training epochs")->capture_default_str();
  app->add_option("--inputs", o->inputs, "6 or 9")
      ->capture_default_str()
      ->check(CLI::IsMember({6, 9}));
  app->add_option("--test-fraction", o->test_fraction, "Held-out share")->capture_default_str();
  app->add_option("--workers", o->workers, "Threads (0: one per core)")->capture_default_str();
  app->add_option("--json", o->json, "Results as JSON");
  app->callback([o, name] { o->kind = name; });
  return app;
}

}  // namespace

Command AddStudyCommand(CLI::App& root) {
  auto o = std::make_shared<StudyOptions>();
  CLI::App* app = root.add_subcommand("study", "LCNN studies: error vs clusters or training size");
  app->require_subcommand(1);
  CLI::App* clusters = AddStudy(*app, "clusters", "Train and test error vs cluster count", o);
  clusters->add_option("--clusters", o->clusters, "Cluster counts")->capture_default_str();
  clusters->add_option("--train-rows", o->train_rows, "Training rows per run")
      ->capture_default_str();
  CLI::App* size = AddStudy(*app, "trainsize", "Train and test error vs training-set size", o);
  size->add_option("--sizes", o->sizes, "Training rows")->capture_default_str();
  size->add_option("--clusters", o->fixed_clusters, "Cluster count")->capture_default_str();
  return {app, [o] { return RunStudy(*o); }};
}

}  // namespace hexapod::cli
