// `hexapod study clusters|trainsize`: the LCNN studies of SPEC §6 (error vs cluster count, error
// vs training-set size), mean and standard deviation over seeds.

#include <cmath>
#include <cstdio>
#include <memory>

#include "server/cli/command.hpp"
#include "server/cli/data_file.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/ranges.hpp"
#include "server/jobs/lcnn_jobs.hpp"
#include "sim/model/robot_spec.hpp"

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

int RunStudy(const StudyOptions& o) {
  jobs::StudySetup setup;
  Dataset data;
  std::string sha;
  try {
    const auto j = ParseJointName(o.joint);
    if (!j) throw std::invalid_argument("--joint: unknown joint '" + o.joint + "'");
    setup.kind = o.kind;
    setup.joint = *j;
    setup.joint_name = o.joint;
    for (double v : ParseNumberList(o.kind == "clusters" ? o.clusters : o.sizes,
                                    o.kind == "clusters" ? "--clusters" : "--sizes")) {
      if (v < 1 || v != std::floor(v)) {
        throw std::invalid_argument("settings must be positive integers, got " + std::to_string(v));
      }
      setup.settings.push_back(static_cast<int>(v));
    }
    setup.seeds = o.seeds;
    setup.train_rows = o.train_rows;
    setup.fixed_clusters = o.fixed_clusters;
    setup.epochs = o.epochs;
    setup.inputs = o.inputs;
    setup.test_fraction = o.test_fraction;
    setup.data = o.data;
    setup.Validate();
    data = JointDataset(ReadNumericCsv(o.data), setup.joint, o.inputs);
    sha = Sha256OfFile(o.data);
    setup.CheckRows(data);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod study: %s\n", e.what());
    return kExitBadInput;
  }

  const std::size_t runs = setup.settings.size() * static_cast<std::size_t>(o.seeds);
  ProgressBar bar("study", static_cast<double>(runs), "trainings");
  const nlohmann::json doc = jobs::RunLcnnStudy(
      setup, data, sha, o.workers,
      [&](std::size_t done, std::size_t) { bar.Update(static_cast<double>(done)); }, nullptr);
  bar.Finish();

  const char* label = o.kind == "clusters" ? "clusters" : "train_rows";
  std::printf("%-10s %14s %14s %14s %14s\n", label, "train mean", "train std", "test mean",
              "test std");
  for (const auto& r : doc["results"]) {
    std::printf("%-10d %14.5f %14.5f %14.5f %14.5f\n", r[label].get<int>(),
                r["train_mse_mean"].get<double>(), r["train_mse_std"].get<double>(),
                r["test_mse_mean"].get<double>(), r["test_mse_std"].get<double>());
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
