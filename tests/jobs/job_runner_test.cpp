// server/jobs: RunJob and ValidateJobSpec on small real jobs — the schema's defaults are the
// CLI's, results are deterministic, references resolve, cancellation and bad input are reported.

#include "server/jobs/job_runner.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/schema.hpp"
#include "sim/experiments/limb_experiments.hpp"
#include "sim/experiments/terrain_suite.hpp"
#include "sim/learn/trainer.hpp"

namespace hexapod::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A fresh output directory per test, removed afterwards.
class JobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("hexapod_job_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  JobContext Context(const fs::path& sub = "") {
    JobContext ctx;
    ctx.out_dir = dir_ / sub;
    fs::create_directories(ctx.out_dir);
    return ctx;
  }
  static std::string Read(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  static bool HasArtifact(const JobOutcome& o, const std::string& name) {
    return std::any_of(o.artifacts.begin(), o.artifacts.end(),
                       [&](const Artifact& a) { return a.name == name; });
  }
  fs::path dir_;
};

TEST(JobKinds, AreTheSchemaKinds) {
  const json schema = json::parse(api::SchemaText("job_spec"));
  std::vector<std::string> from_schema = schema["properties"]["kind"]["enum"];
  std::vector<std::string> kinds = JobKinds();
  std::sort(from_schema.begin(), from_schema.end());
  std::sort(kinds.begin(), kinds.end());
  EXPECT_EQ(kinds, from_schema);
  for (const auto& k : kinds) {
    EXPECT_NO_THROW(api::SchemaText("job_" + k)) << "no schema for kind " << k;
  }
}

TEST_F(JobTest, StepResponseDefaultsAreTheCliDefaults) {
  // Only the duration is given: gains, target and tolerance come from the schema's defaults,
  // which must be `hexapod step-response`'s (LimbRunSpec's).
  const JobOutcome o = RunJob({{"kind", "step_response"}, {"seconds", 0.5}}, Context());
  const LimbRunSpec cli;
  const json& run = o.result["run"];
  EXPECT_EQ(run["gains"]["kp"], cli.gains.kp);
  EXPECT_EQ(run["gains"]["ki"], cli.gains.ki);
  EXPECT_EQ(run["gains"]["kd"], cli.gains.kd);
  EXPECT_EQ(run["target_deg"], cli.target_deg);
  EXPECT_EQ(run["tolerance_deg"], cli.tolerance_deg);
  EXPECT_EQ(run["rig"]["gravity_z"], cli.rig.gravity_z);
  EXPECT_EQ(o.result["job"]["spec"]["kp"], cli.gains.kp);
}

TEST_F(JobTest, SweepDefaultsAreTheCliDefaults) {
  const JobOutcome o =
      RunJob({{"kind", "sweep"}, {"kp", 1}, {"ki", 1}, {"seconds", 0.2}}, Context());
  EXPECT_EQ(o.result["run"]["kd"], 0.1);  // sweep's --kd
  EXPECT_EQ(o.result["run"]["target_deg"], 45.0);
  EXPECT_EQ(o.result["pairs"], 1);
  // The default grids are --kp and --ki's 0.1:10.2:0.1, GridAxis's defaults.
  const GridAxis axis;
  const json properties = json::parse(api::SchemaText("job_sweep"))["properties"];
  for (const char* k : {"kp", "ki"}) {
    EXPECT_EQ(properties[k]["default"],
              json({{"start", axis.start}, {"stop", axis.stop}, {"step", axis.step}}))
        << k;
  }
}

TEST_F(JobTest, SimulateDefaultsAreTheCliDefaults) {
  const JobOutcome o = RunJob({{"kind", "simulate"}, {"seconds", 0.05}, {"csv", false}}, Context());
  const json& run = o.result["run"];
  EXPECT_EQ(run["preset"], "default");
  EXPECT_EQ(run["seed"], 1);
  EXPECT_EQ(run["start"], "stand");
  EXPECT_EQ(run["stand_s"], 0.5);
  EXPECT_EQ(run["walk"], true);
  EXPECT_EQ(run["terrain"], "flat");
  EXPECT_EQ(run["physics"]["dt_s"], PhysicsConfig{}.dt_s);
  EXPECT_EQ(run["physics"]["solver"], "step");
  EXPECT_EQ(run["physics"]["quick_iterations"], PhysicsConfig{}.quick_iterations);
  EXPECT_EQ(run["physics"]["contact_threshold_n"], PhysicsConfig{}.contact_threshold_n);
  EXPECT_EQ(o.result["completed"], true);
  EXPECT_FALSE(HasArtifact(o, "simulate.csv"));
  EXPECT_TRUE(HasArtifact(o, "result.json"));
}

TEST_F(JobTest, TerrainSuiteAndTrainDefaultsAreTheSimDefaults) {
  const TerrainSuiteSpec suite;
  const json s = json::parse(api::SchemaText("job_terrain_suite"))["properties"];
  EXPECT_EQ(s["heights_m"]["default"], json(suite.heights_m));
  EXPECT_EQ(s["seeds"]["default"], suite.seeds);
  EXPECT_EQ(s["seconds"]["default"], suite.seconds);
  EXPECT_EQ(s["density_per_m2"]["default"], suite.terrain.density_per_m2);
  EXPECT_EQ(s["box_size_m"]["default"], suite.terrain.box_size_m);
  EXPECT_EQ(s["cell_m"]["default"], suite.terrain.cell_m);
  const TrainConfig train;
  const json t = json::parse(api::SchemaText("job_train"))["properties"];
  EXPECT_EQ(t["clusters"]["default"], train.clusters);
  EXPECT_EQ(t["epochs"]["default"], train.epochs);
  EXPECT_EQ(t["learning_rate"]["default"], train.learning_rate);
}

TEST_F(JobTest, DivergedSimulationIsAResult) {
  // Stiff gains on a coarse time step blow up within a fraction of a second.
  const json spec = json::parse(R"({"kind": "simulate", "seconds": 2, "dt_s": 0.05, "joints": [
      {"joint": "all", "controller": "pid", "gains": {"kp": 1000, "ki": 0, "kd": 50}}]})");
  const JobOutcome o = RunJob(spec, Context());
  EXPECT_EQ(o.result["completed"], false);
  ASSERT_TRUE(o.result["divergence"].is_object());
  EXPECT_LT(o.result["divergence"]["t_s"].get<double>(), 2.0);
  EXPECT_FALSE(o.result["divergence"]["reason"].get<std::string>().empty());
  // Its recording up to the divergence is an artifact like any other.
  EXPECT_TRUE(HasArtifact(o, "simulate.csv"));
  EXPECT_FALSE(fs::exists(dir_ / "simulate.csv.partial"));
}

TEST_F(JobTest, SameSpecSameResultAndArtifacts) {
  const json spec = {{"kind", "step_response"}, {"seconds", 1}, {"picture", false}};
  JobOutcome a = RunJob(spec, Context("a"));
  JobOutcome b = RunJob(spec, Context("b"));
  a.result.erase("timing");
  b.result.erase("timing");
  EXPECT_EQ(a.result, b.result);
  EXPECT_EQ(Read(dir_ / "a" / "step_response.csv"), Read(dir_ / "b" / "step_response.csv"));
  EXPECT_FALSE(HasArtifact(a, "step_response.png"));
}

TEST_F(JobTest, SweepGivesTheSameCsvOnAnyWorkerCount) {
  const json spec = {{"kind", "sweep"},
                     {"kp", {{"start", 1}, {"stop", 3}, {"step", 1}}},
                     {"ki", {{"start", 1}, {"stop", 2}, {"step", 1}}},
                     {"seconds", 0.5},
                     {"picture", false}};
  JobContext one = Context("one");
  one.workers = 1;
  JobContext three = Context("three");
  three.workers = 3;
  const JobOutcome a = RunJob(spec, one);
  RunJob(spec, three);
  EXPECT_EQ(a.result["pairs"], 6);
  const std::string csv = Read(dir_ / "one" / "sweep.csv");
  EXPECT_EQ(csv, Read(dir_ / "three" / "sweep.csv"));
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);  // header + 6 pairs
}

TEST_F(JobTest, ResultJsonIsTheReturnedResult) {
  const JobOutcome o = RunJob({{"kind", "step_response"}, {"seconds", 0.2}}, Context());
  EXPECT_EQ(json::parse(Read(dir_ / "result.json")), o.result);
  ASSERT_FALSE(o.artifacts.empty());
  EXPECT_EQ(o.artifacts.back().name, "result.json");
  for (const auto& a : o.artifacts) EXPECT_TRUE(fs::is_regular_file(dir_ / a.name)) << a.name;
}

TEST_F(JobTest, ProgressRisesToOne) {
  std::vector<double> fractions;
  JobContext ctx = Context();
  ctx.progress = [&](double f, std::string_view) { fractions.push_back(f); };
  RunJob({{"kind", "simulate"}, {"seconds", 1}, {"csv", false}}, ctx);
  ASSERT_GE(fractions.size(), 2u);
  EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
  EXPECT_EQ(fractions.front(), 0.0);
  EXPECT_EQ(fractions.back(), 1.0);
}

TEST_F(JobTest, CancelledJobsThrowJobCancelled) {
  CancelToken cancel{true};
  JobContext ctx = Context();
  ctx.cancel = &cancel;
  EXPECT_THROW(RunJob({{"kind", "simulate"}, {"seconds", 2}}, ctx), JobCancelled);
  EXPECT_THROW(RunJob({{"kind", "sweep"}, {"seconds", 0.5}}, ctx), JobCancelled);
  EXPECT_THROW(RunJob({{"kind", "evolve"}, {"problem", "rastrigin"}}, ctx), JobCancelled);
  EXPECT_FALSE(fs::exists(dir_ / "result.json"));
}

TEST_F(JobTest, BadSpecsAreInputErrorsNamingTheField) {
  const auto message = [&](const json& spec) -> std::string {
    try {
      RunJob(spec, Context());
    } catch (const JobInputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  EXPECT_NE(message({{"kind", "sweep"}, {"seconds", -1}}).find("/seconds"), std::string::npos);
  EXPECT_NE(
      message({{"kind", "sweep"}, {"kp", {{"start", 3}, {"stop", 1}, {"step", 1}}}}).find("kp"),
      std::string::npos);
  EXPECT_NE(
      message({{"kind", "study"}, {"study", "clusters"}, {"data", "no/such.csv"}}).find("data"),
      std::string::npos);
  EXPECT_NE(message(json::parse(R"({"kind": "simulate", "gait": {"tolerance_deg": 0}})"))
                .find("/gait/tolerance_deg"),
            std::string::npos);
}

TEST_F(JobTest, ValidateReportsEverySchemaProblem) {
  try {
    ValidateJobSpec({{"kind", "step_response"}, {"kp", -1}, {"seconds", "x"}});
    FAIL() << "expected a SchemaError";
  } catch (const api::SchemaError& e) {
    ASSERT_EQ(e.problems().size(), 2u);
  }
  EXPECT_NO_THROW(ValidateJobSpec({{"kind", "train"}, {"data", {"x.csv"}}, {"joint", "all"}}));
}

TEST_F(JobTest, ReferencesGoThroughTheResolver) {
  // A recording, then a training that names it by a reference only the resolver knows.
  const JobOutcome rec = RunJob({{"kind", "record"}, {"seconds", 1}}, Context("rec"));
  EXPECT_EQ(rec.result["rows"], 200);
  std::vector<std::string> asked;
  const auto resolve = [&](std::string_view ref, std::string_view what) -> fs::path {
    asked.push_back(std::string(what) + " " + std::string(ref));
    if (ref != "job:rec/record.csv") throw JobInputError("unknown reference");
    return dir_ / "rec" / "record.csv";
  };
  const json spec = {{"kind", "train"},      {"data", {"job:rec/record.csv"}},
                     {"joint", "leg1.hip1"}, {"clusters", 2},
                     {"epochs", 3},          {"picture", false}};
  EXPECT_NO_THROW(ValidateJobSpec(spec, resolve));
  JobContext ctx = Context("train");
  ctx.resolve = resolve;
  const JobOutcome o = RunJob(spec, ctx);
  EXPECT_TRUE(HasArtifact(o, "leg1.hip1.json"));
  EXPECT_TRUE(HasArtifact(o, "leg1.hip1.curve.csv"));
  EXPECT_TRUE(HasArtifact(o, "leg1.hip1.predictions.csv"));
  EXPECT_EQ(o.result["joints"]["leg1.hip1"]["predictions"], "leg1.hip1.predictions.csv");
  EXPECT_EQ(o.result["run"]["data"], json({"job:rec/record.csv"}));
  EXPECT_FALSE(asked.empty());
  EXPECT_EQ(asked.front(), "data job:rec/record.csv");

  json other = spec;
  other["data"] = {"job:other/record.csv"};
  try {
    ValidateJobSpec(other, resolve);
    FAIL() << "expected a JobInputError";
  } catch (const JobInputError& e) {
    EXPECT_NE(std::string(e.what()).find("data/0"), std::string::npos) << e.what();
  }
}

TEST_F(JobTest, TrainingSeveralJointsWritesOneModelEach) {
  RunJob({{"kind", "record"}, {"seconds", 1}}, Context("rec"));
  JobContext ctx = Context("train");
  ctx.workers = 2;
  const JobOutcome o = RunJob({{"kind", "train"},
                               {"data", {(dir_ / "rec" / "record.csv").string()}},
                               {"joint", "leg2"},
                               {"clusters", 2},
                               {"epochs", 2},
                               {"picture", false}},
                              ctx);
  for (const char* j : {"leg2.hip1", "leg2.hip2", "leg2.knee"}) {
    EXPECT_TRUE(HasArtifact(o, std::string(j) + ".json")) << j;
    EXPECT_TRUE(o.result["joints"].contains(j)) << j;
  }
  EXPECT_FALSE(o.result.contains("train_mse"));  // only for a single joint
}

}  // namespace
}  // namespace hexapod::jobs
