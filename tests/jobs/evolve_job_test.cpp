// The evolve job's task branch (robot evolution): its artifacts and result, the same bytes on any
// worker count, cancel and resume ending where an uninterrupted run ends, starting networks
// through the resolver, and bad specs refused naming the field. Tiny runs: 2 joints, fractions of
// a simulated second, a few generations.

#include "server/jobs/evolve_job.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/schema.hpp"
#include "server/jobs/job_runner.hpp"
#include "sim/experiments/robot_evolution.hpp"

namespace hexapod::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kModel = std::string(HEXAPOD_SOURCE_DIR) + "/tests/testdata/leg1_hip1_lcnn.json";

// A fresh output directory per test, removed afterwards.
class EvolveJobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("hexapod_evolve_job_test_" + std::string(info->name()) +
                                        "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  JobContext Context(const fs::path& sub, int workers = 1) {
    JobContext ctx;
    ctx.out_dir = dir_ / sub;
    ctx.workers = workers;
    fs::create_directories(ctx.out_dir);
    return ctx;
  }
  std::string Read(const fs::path& sub, const std::string& name) const {
    std::ifstream in(dir_ / sub / name, std::ios::binary);
    EXPECT_TRUE(in) << (dir_ / sub / name);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  static const Artifact* Find(const JobOutcome& o, const std::string& name) {
    const auto it = std::find_if(o.artifacts.begin(), o.artifacts.end(),
                                 [&](const Artifact& a) { return a.name == name; });
    return it == o.artifacts.end() ? nullptr : &*it;
  }
  // The message of the JobInputError (or schema error) RunJob throws, "(no error)" if none.
  std::string Refusal(const json& spec, JobContext ctx) {
    try {
      RunJob(spec, ctx);
    } catch (const JobInputError& e) {
      return e.what();
    }
    return "(no error)";
  }
  fs::path dir_;
};

// Standing on two joints of leg 1 for 0.2 s per evaluation.
json TinySpec(int generations) {
  return {{"kind", "evolve"},
          {"task", "stand"},
          {"joints", {"leg1.hip1", "leg1.hip2"}},
          {"seconds", 0.2},
          {"generations", generations},
          {"seed", 3},
          {"stop_at_target", false},
          {"picture", false}};
}

TEST_F(EvolveJobTest, WritesTheCliFilesAndReportsTheSummary) {
  const JobOutcome o = RunJob(TinySpec(3), Context("run"));
  for (const char* joint : {"leg1.hip1", "leg1.hip2"}) {
    const Artifact* model = Find(o, std::string(joint) + ".json");
    ASSERT_NE(model, nullptr) << joint;
    EXPECT_EQ(model->role, "model");
    EXPECT_EQ(model->content_type, "application/json");
    const json m = json::parse(Read("run", model->name));
    EXPECT_EQ(m["joint"], joint);
    EXPECT_EQ(m["evolution"]["generations"], 3);
    EXPECT_EQ(o.result["models"][joint], model->name);
  }
  ASSERT_NE(Find(o, "history.csv"), nullptr);
  EXPECT_EQ(Find(o, "history.csv")->role, "data");
  ASSERT_NE(Find(o, "summary.json"), nullptr);
  ASSERT_NE(Find(o, "checkpoint.json"), nullptr);
  EXPECT_EQ(Find(o, "checkpoint.json")->role, "checkpoint");
  EXPECT_EQ(Find(o, "history.png"), nullptr);         // picture: false
  EXPECT_FALSE(fs::exists(dir_ / "run" / "models"));  // the models sit next to the rest
  for (const Artifact& a : o.artifacts) EXPECT_TRUE(fs::is_regular_file(dir_ / "run" / a.name));

  const std::string history = Read("run", "history.csv");
  EXPECT_EQ(history.substr(0, history.find('\n')),
            "generation,best,mean,evaluations,best_distance_m,best_fell,leg1.hip1,leg1.hip2");
  EXPECT_EQ(std::count(history.begin(), history.end(), '\n'), 4);  // header + 3 generations

  // The result is summary.json, its wall time in "timing" only.
  json summary = json::parse(Read("run", "summary.json"));
  EXPECT_TRUE(summary.contains("wall_s"));
  summary.erase("wall_s");
  for (const auto& [key, value] : summary.items()) EXPECT_EQ(o.result[key], value) << key;
  EXPECT_FALSE(o.result.contains("wall_s"));
  EXPECT_TRUE(o.result["timing"]["wall_s"].is_number());
  EXPECT_EQ(o.result["seed"], 3);
  EXPECT_EQ(o.result["generations_done"], 3);
  EXPECT_TRUE(o.result["best_fitness"].is_number());
  EXPECT_TRUE(o.result["distance_m"].is_number());
  EXPECT_EQ(o.result["evaluations"], 4);  // study-ga: the starting pair, then one per round
  EXPECT_EQ(o.result["spec"]["joints"], "leg1.hip1,leg1.hip2");

  // What ran: the schema's defaults filled in.
  const json& spec = o.result["job"]["spec"];
  EXPECT_EQ(spec["controller"], "lcnn");
  EXPECT_EQ(spec["optimizer"], "study-ga");
  EXPECT_EQ(spec["crossover"], "blend");
  EXPECT_EQ(spec["checkpoint_every"], 25);
  EXPECT_TRUE(spec["target"].is_null());
  EXPECT_EQ(spec["init"], json::array());
  EXPECT_EQ(o.result["spec"]["target"], 0.9);  // standing's target
}

TEST_F(EvolveJobTest, TheTaskDefaultsAreTheSimDefaults) {
  // Every default but the generations (the CLI's --generations, shared with Rastrigin) is
  // RobotEvolutionSpec's; tests/cli/jobs_test.sh compares a job with the CLI's own defaults.
  const RobotEvolutionSpec sim;
  const json p = json::parse(api::SchemaText("job_evolve"))["definitions"]["task"]["properties"];
  EXPECT_EQ(p["optimizer"]["default"], sim.optimizer);
  EXPECT_EQ(p["seconds"]["default"], sim.seconds);
  EXPECT_EQ(p["seed"]["default"], sim.seed);
  EXPECT_EQ(p["init_spread"]["default"], sim.init_spread);
  EXPECT_EQ(p["population"]["default"], sim.population);
  EXPECT_EQ(p["checkpoint_every"]["default"], sim.checkpoint_every);
  EXPECT_EQ(p["stop_at_target"]["default"], sim.stop_at_target);
  EXPECT_EQ(p["crossover"]["default"], std::string(CrossoverName(sim.ga.crossover)));
  EXPECT_EQ(p["walk_fitness"]["default"], std::string(WalkFitnessName(sim.walk_fitness)));
  EXPECT_EQ(p["generations"]["default"], 3000);
}

TEST_F(EvolveJobTest, SameBytesOnAnyWorkerCount) {
  // DE with 4 candidates per round: the rounds' simulations run in parallel.
  json spec = TinySpec(2);
  spec["optimizer"] = "de";
  spec["population"] = 4;
  JobOutcome one = RunJob(spec, Context("one", 1));
  JobOutcome three = RunJob(spec, Context("three", 3));
  EXPECT_EQ(Read("one", "history.csv"), Read("three", "history.csv"));
  EXPECT_EQ(Read("one", "leg1.hip1.json"), Read("three", "leg1.hip1.json"));
  EXPECT_EQ(Read("one", "leg1.hip2.json"), Read("three", "leg1.hip2.json"));
  one.result.erase("timing");
  three.result.erase("timing");
  EXPECT_EQ(one.result, three.result);
  EXPECT_EQ(one.result["evaluations"], 8);
}

TEST_F(EvolveJobTest, CancelThenResumeEndsWhereAnUninterruptedRunEnds) {
  // Walking for 1 s: long enough that the first report past the start comes mid-run.
  json spec = TinySpec(30);
  spec["task"] = "walk";
  spec["seconds"] = 1;
  spec["checkpoint_every"] = 4;
  const JobOutcome straight = RunJob(spec, Context("straight"));

  // Cancelled at the first progress report past the start (wherever the run has got to by
  // then): a checkpoint and no result.
  CancelToken cancel{false};
  JobContext cut = Context("cut");
  cut.cancel = &cancel;
  cut.progress = [&](double, std::string_view message) {
    if (message.starts_with("generation")) cancel = true;
  };
  EXPECT_THROW(RunJob(spec, cut), JobCancelled);
  EXPECT_TRUE(fs::is_regular_file(dir_ / "cut" / "checkpoint.json"));
  EXPECT_FALSE(fs::exists(dir_ / "cut" / "result.json"));

  JobContext again = Context("cut");
  again.resume = true;
  const JobOutcome resumed = RunJob(spec, again);
  EXPECT_EQ(Read("cut", "history.csv"), Read("straight", "history.csv"));
  EXPECT_EQ(Read("cut", "leg1.hip1.json"), Read("straight", "leg1.hip1.json"));
  EXPECT_EQ(Read("cut", "leg1.hip2.json"), Read("straight", "leg1.hip2.json"));
  json a = straight.result, b = resumed.result;
  a.erase("timing");
  b.erase("timing");
  EXPECT_EQ(a, b);
}

TEST_F(EvolveJobTest, ResumingContinuesTheCheckpointedRun) {
  // A 3-generation run continued to 6 (its checkpoint is at 3) equals 6 straight, and says it
  // continued; the starting network comes through the resolver and the check that the checkpoint
  // is this run's compares it too.
  std::vector<std::string> asked;
  const auto resolve = [&](std::string_view ref, std::string_view what) -> fs::path {
    asked.push_back(std::string(what) + " " + std::string(ref));
    if (ref != "model:start") throw JobInputError("no model '" + std::string(ref) + "'");
    return kModel;
  };
  json spec = TinySpec(6);
  spec["init"] = {"model:start"};
  JobContext straight = Context("straight");
  straight.resolve = resolve;
  RunJob(spec, straight);
  ASSERT_FALSE(asked.empty());
  EXPECT_EQ(asked.front(), "model model:start");

  json shorter = spec;
  shorter["generations"] = 3;
  JobContext first = Context("two_sessions");
  first.resolve = resolve;
  RunJob(shorter, first);
  JobContext second = Context("two_sessions");
  second.resolve = resolve;
  second.resume = true;
  std::vector<std::string> messages;
  second.progress = [&](double, std::string_view m) { messages.emplace_back(m); };
  RunJob(spec, second);
  EXPECT_EQ(Read("two_sessions", "history.csv"), Read("straight", "history.csv"));
  EXPECT_EQ(Read("two_sessions", "leg1.hip1.json"), Read("straight", "leg1.hip1.json"));
  // The last round's report always gets through the progress throttle.
  EXPECT_TRUE(std::any_of(messages.begin(), messages.end(), [](const std::string& m) {
    return m.starts_with("generation 6/6") && m.ends_with("(resumed at generation 3)");
  }));
}

TEST_F(EvolveJobTest, ResumeRefusesAnotherRunsCheckpoint) {
  RunJob(TinySpec(2), Context("run"));
  // Without resume, a directory that holds a run is not overwritten.
  EXPECT_NE(Refusal(TinySpec(2), Context("run")).find("checkpoint.json"), std::string::npos);
  JobContext ctx = Context("run");
  ctx.resume = true;
  json other = TinySpec(2);
  other["seed"] = 4;
  EXPECT_NE(Refusal(other, ctx).find("seed: differs"), std::string::npos);
  EXPECT_NE(Refusal(TinySpec(1), ctx).find("generations 1: the checkpoint already has 2"),
            std::string::npos);
}

TEST_F(EvolveJobTest, BadTaskSpecsAreRefusedNamingTheField) {
  const auto refusal = [&](const json& fields) {
    json spec = TinySpec(2);
    spec.update(fields);
    return Refusal(spec, Context("bad"));
  };
  const auto names = [](const std::string& message, const std::string& field) {
    return message.find(field) != std::string::npos;
  };
  EXPECT_PRED2(names, refusal({{"task", "fly"}}), "/task");
  EXPECT_PRED2(names, refusal({{"seconds", -1}}), "/seconds");
  EXPECT_PRED2(names, refusal({{"generations", 0}}), "/generations");
  EXPECT_PRED2(names, refusal({{"controller", "pid"}}), "/controller");
  EXPECT_PRED2(names, refusal({{"joints", {"leg9.hip1"}}}), "/joints/0");
  EXPECT_PRED2(names, refusal({{"crossover", "zip"}}), "/crossover");
  EXPECT_PRED2(names, refusal({{"target", -0.5}}), "/target");
  EXPECT_PRED2(names, refusal({{"dims", 3}}), "dims");  // a Rastrigin field
  EXPECT_PRED2(names, refusal({{"problem", "rastrigin"}}), "problem");
  EXPECT_PRED2(names, refusal({{"init", {"no/such/model.json"}}}), "init/0");
  // A starting network for a joint that does not evolve.
  EXPECT_PRED2(names, refusal({{"joints", "leg2.knee"}, {"init", {kModel}}}),
               "init/0: a model for leg1.hip1, which is not an evolved joint");
  EXPECT_EQ(fs::directory_iterator(dir_ / "bad"), fs::directory_iterator());  // nothing written
  // ValidateJobSpec (the server's check before it accepts a job) refuses the same.
  EXPECT_THROW(ValidateJobSpec({{"kind", "evolve"}, {"task", "stand"}, {"seconds", -1}}),
               std::invalid_argument);
  EXPECT_NO_THROW(ValidateJobSpec({{"kind", "evolve"}, {"task", "walk"}}));
}

// --- the Rastrigin branch
// -------------------------------------------------------------------------

TEST_F(EvolveJobTest, RastriginJobIsTheStudyOnAnyWorkerCount) {
  FunctionStudySpec s;
  s.optimizer = "de";
  s.generations = 40;
  s.seeds = {1, 2, 3, 4, 5};
  const json direct = RastriginStudyDocument(s, RunRastriginStudy(s, 1));
  const JobOutcome o = RunJob({{"kind", "evolve"},
                               {"problem", "rastrigin"},
                               {"optimizer", "de"},
                               {"generations", 40},
                               {"seeds", {1, 2, 3, 4, 5}},
                               {"picture", false}},
                              Context("job", 3));
  EXPECT_EQ(o.result["runs"], direct["runs"]);
  EXPECT_EQ(o.result["summary"], direct["summary"]);
  // A token that is never set changes nothing.
  CancelToken never{false};
  const FunctionStudy with_token = RunRastriginStudy(s, 2, {}, &never);
  EXPECT_FALSE(with_token.cancelled);
  EXPECT_EQ(RastriginStudyDocument(s, with_token)["runs"], direct["runs"]);
}

TEST_F(EvolveJobTest, RastriginStudiesStopWithinARun) {
  // Two CMA-ES runs of millions of evaluations (seconds each), cancelled at the first progress
  // report: they stop inside their generation loops.
  FunctionStudySpec s;
  s.dims = 10;
  s.a = 10;
  s.optimizer = "cmaes";
  s.seeds = {1, 2};
  CancelToken cancel{false};
  const FunctionStudy study = RunRastriginStudy(
      s, 2, [&](std::size_t, std::size_t) { cancel = true; }, &cancel);
  EXPECT_TRUE(study.cancelled);
  CancelToken before{true};
  EXPECT_TRUE(RunRastriginStudy(s, 2, {}, &before).cancelled);
}

}  // namespace
}  // namespace hexapod::jobs
