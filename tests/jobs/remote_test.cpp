// Batch items that can run in other processes (sim/experiments/evaluator.hpp,
// server/jobs/remote.hpp) and the server's MPI launch (server/mpi/mpi_launch.hpp), without MPI:
// items rebuilt from their context give the same numbers bit for bit, an evolution or a sweep
// evaluated "elsewhere" (a fake remote evaluator that rebuilds the items and runs them out of
// order) gives the threaded result, and the launch maps a child's progress, result, exit codes and
// cancellation as RunJob would. The real MPI runs are tests/cli/mpi_test.sh and
// tests/server/mpi_test.py.

#include "server/jobs/remote.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include "api/lcnn_codec.hpp"
#include "server/mpi/mpi_launch.hpp"

namespace hexapod::jobs {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const std::string kModel = std::string(HEXAPOD_SOURCE_DIR) + "/tests/testdata/leg1_hip1_lcnn.json";

RobotEvolutionSpec SmallSpec(const std::string& optimizer) {
  RobotEvolutionSpec spec;
  spec.optimizer = optimizer;
  spec.joints = {JointIndex(1, JointKind::kHip1), JointIndex(2, JointKind::kKnee)};
  spec.random_shape.clusters = 2;
  spec.seconds = 0.3;
  spec.final_window_s = 0.1;
  spec.generations = 4;
  spec.population = 5;
  spec.seed = 5;
  spec.checkpoint_every = 0;
  return spec;
}

// Bit-for-bit equality of two items' numbers (NaN included).
bool SameBits(const ItemData& a, const ItemData& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// What a remote evaluator does, in one process: the items are rebuilt from the context (as a
// worker rank does), the given local function is ignored, and they run last to first.
class RebuildingEvaluator final : public BatchEvaluator {
 public:
  RebuildingEvaluator(std::string_view kind, std::string context)
      : item_(RemoteItem(kind, context)) {}
  bool Evaluate(std::size_t count, const std::vector<ItemData>& inputs, const ItemFn&,
                std::vector<ItemData>& results, const ProgressFn&, const CancelToken*) override {
    results.assign(count, {});
    for (std::size_t i = count; i-- > 0;) {
      results[i] = item_(i, inputs.empty() ? ItemData{} : inputs[i]);
    }
    ++batches;
    return true;
  }
  int batches = 0;

 private:
  ItemFn item_;
};

class FakeBackend final : public RemoteBackend {
 public:
  explicit FakeBackend(int workers) : workers_(workers) {}
  int Workers() const override { return workers_; }
  std::string Describe() const override { return "fake"; }
  std::unique_ptr<BatchEvaluator> Bind(std::string_view kind, std::string context) override {
    bound_kind = std::string(kind);
    return std::make_unique<RebuildingEvaluator>(kind, std::move(context));
  }
  bool Stopped() const override { return false; }
  std::string StopReason() const override { return {}; }
  std::string bound_kind;

 private:
  int workers_;
};

TEST(ThreadEvaluator, ResultsInIndexOrderAndCancel) {
  ThreadEvaluator threads(2);
  std::vector<ItemData> inputs;
  for (int i = 0; i < 50; ++i) inputs.push_back({static_cast<double>(i), 0.5});
  std::vector<ItemData> results;
  const ItemFn square = [](std::size_t i, const ItemData& in) {
    return ItemData{static_cast<double>(i), in[0] * in[0] + in[1]};
  };
  ASSERT_TRUE(threads.Evaluate(inputs.size(), inputs, square, results, {}, nullptr));
  ASSERT_EQ(results.size(), 50u);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(results[i], (ItemData{1.0 * i, 1.0 * i * i + 0.5}));
  EXPECT_THROW(threads.Evaluate(3, inputs, square, results, {}, nullptr), std::invalid_argument);

  CancelToken cancel{true};
  EXPECT_FALSE(threads.Evaluate(inputs.size(), inputs, square, results, {}, &cancel));
  EXPECT_TRUE(threads.Evaluate(0, {}, square, results, {}, nullptr));
  EXPECT_TRUE(results.empty());
}

TEST(RemoteItems, TrialAndRowNumbersRoundTrip) {
  RobotTrial t;
  t.diverged = true;
  t.distance_m = -0.125;
  t.seconds_run = 1.0 / 3.0;
  for (int j = 0; j < kJointCount; ++j) {
    t.error_deg[j] = j * 0.1;
    t.sub_fitness[j] = -j / 7.0;
  }
  const RobotTrial back = DecodeTrial(EncodeTrial(t));
  EXPECT_TRUE(back.diverged);
  EXPECT_FALSE(back.fell);
  EXPECT_EQ(back.distance_m, t.distance_m);
  EXPECT_EQ(back.seconds_run, t.seconds_run);
  EXPECT_EQ(back.error_deg, t.error_deg);
  EXPECT_EQ(back.sub_fitness, t.sub_fitness);
  EXPECT_THROW(DecodeTrial({1.0, 2.0}), std::invalid_argument);

  const GainSweepRow with{1.5, 2.5, 0.1, 38.25, 0.13, false};
  const GainSweepRow without{1.5, 2.5, 0.1, 1e9, std::nullopt, true};
  EXPECT_EQ(DecodeSweepRow(EncodeSweepRow(with)).time_to_target_s, 0.13);
  EXPECT_FALSE(DecodeSweepRow(EncodeSweepRow(without)).time_to_target_s.has_value());
  EXPECT_TRUE(DecodeSweepRow(EncodeSweepRow(without)).diverged);
  EXPECT_THROW(DecodeSweepRow({}), std::invalid_argument);
}

TEST(RemoteItems, RobotTrialsRebuiltFromTheContextAreTheSame) {
  RobotEvolutionSpec spec = SmallSpec("cmaes");
  spec.task = EvolutionTask::kWalk;
  spec.joints = {JointIndex(1, JointKind::kHip1), JointIndex(2, JointKind::kKnee)};
  spec.init[spec.joints[0]] = {api::LoadLcnnModel(kModel)};  // a trained start, with scaling
  const ItemFn local = RobotTrialItem(spec);
  const ItemFn remote = RemoteItem(kRobotTrialItems, RobotTrialContext(spec));
  const std::size_t weights =
      static_cast<std::size_t>(spec.init.at(spec.joints[0])[0].net.params().size() +
                               RandomLcnnModel(spec.random_shape, 0, 1).net.params().size());
  for (int k = 0; k < 3; ++k) {
    ItemData x(weights);
    for (std::size_t i = 0; i < x.size(); ++i)
      x[i] = std::sin(0.37 * static_cast<double>(i) + k) * 0.8;
    const ItemData a = local(k, x), b = remote(k, x);
    EXPECT_EQ(a.size(), kRobotTrialNumbers);
    EXPECT_TRUE(SameBits(a, b)) << "candidate " << k;
  }
  EXPECT_THROW(local(0, ItemData(3)), std::invalid_argument);  // a candidate of the wrong size
}

TEST(RemoteItems, SweepPairsRebuiltFromTheContextAreTheSame) {
  GainSweepSpec spec;
  spec.kp = {1.0, 9.0, 2.0};
  spec.ki = {0.5, 3.0, 0.5};
  spec.run.gains = {0.0, 0.0, 0.3, {}, {}};
  spec.run.seconds = 1.5;
  spec.run.target_deg = 30.0;
  spec.run.tolerance_deg = 3.0;
  spec.run.rig.mass_kg = 0.7;  // not the default rig: the context must carry it
  const ItemFn local = GainSweepItem(spec);
  const ItemFn remote = RemoteItem(kGainSweepItems, GainSweepContext(spec));
  const std::size_t count = spec.kp.Values().size() * spec.ki.Values().size();
  ASSERT_EQ(count, 30u);
  for (std::size_t i = 0; i < count; ++i) EXPECT_TRUE(SameBits(local(i, {}), remote(i, {}))) << i;
  EXPECT_THROW(local(count, {}), std::invalid_argument);
}

TEST(RemoteItems, UnknownKindsAndBadContextsAreRefused) {
  EXPECT_THROW(RemoteItem("dance", "{}"), std::invalid_argument);
  EXPECT_THROW(RemoteItem(kGainSweepItems, "{\"kp\": "), std::invalid_argument);
  EXPECT_THROW(RemoteItem(kGainSweepItems, "{}"), std::invalid_argument);
  EXPECT_THROW(RemoteItem(kRobotTrialItems, "{\"task\": \"fly\"}"), std::invalid_argument);
}

TEST(RemoteItems, EvolutionElsewhereEqualsThreads) {
  for (const std::string optimizer : {"study-ga", "cmaes", "de"}) {
    SCOPED_TRACE(optimizer);
    const RobotEvolutionSpec spec = SmallSpec(optimizer);
    const RobotEvolutionResult threads = RunRobotEvolution(spec, 2);
    RebuildingEvaluator elsewhere(kRobotTrialItems, RobotTrialContext(spec));
    RobotEvolutionHooks hooks;
    hooks.evaluator = &elsewhere;
    const RobotEvolutionResult remote = RunRobotEvolution(spec, 2, hooks);
    EXPECT_EQ(elsewhere.batches, 4);
    ASSERT_EQ(threads.history.size(), remote.history.size());
    for (std::size_t g = 0; g < threads.history.size(); ++g) {
      EXPECT_EQ(threads.history[g].best, remote.history[g].best);
      EXPECT_EQ(threads.history[g].mean, remote.history[g].mean);
      EXPECT_EQ(threads.history[g].joint_fitness, remote.history[g].joint_fitness);
    }
    ASSERT_EQ(threads.models.size(), remote.models.size());
    for (std::size_t i = 0; i < threads.models.size(); ++i) {
      EXPECT_EQ(threads.models[i].net.params(), remote.models[i].net.params());
    }
  }
}

TEST(RemoteItems, SweepElsewhereEqualsThreadsAndMakeEvaluatorChooses) {
  GainSweepSpec spec;
  spec.kp = {2.0, 8.0, 3.0};
  spec.ki = {1.0, 4.0, 1.0};
  spec.run.gains = {0.0, 0.0, 0.1, {}, {}};
  spec.run.seconds = 1.0;
  const auto threads = RunGainSweep(spec, 2);

  FakeBackend none(0), two(2);
  const auto context = [&] { return GainSweepContext(spec); };
  auto here = MakeEvaluator(&none, 2, kGainSweepItems, context);
  EXPECT_NE(dynamic_cast<ThreadEvaluator*>(here.get()), nullptr) << "no workers: threads";
  EXPECT_TRUE(none.bound_kind.empty());
  EXPECT_NE(
      dynamic_cast<ThreadEvaluator*>(MakeEvaluator(nullptr, 1, kGainSweepItems, context).get()),
      nullptr);
  auto remote = MakeEvaluator(&two, 2, kGainSweepItems, context);
  EXPECT_EQ(two.bound_kind, kGainSweepItems);
  const auto rows = RunGainSweep(spec, *remote);
  ASSERT_EQ(rows.size(), threads.size());
  ASSERT_EQ(rows.size(), 12u);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].kp, threads[i].kp);
    EXPECT_EQ(rows[i].ki, threads[i].ki);
    EXPECT_EQ(rows[i].sum_sq_error, threads[i].sum_sq_error);
    EXPECT_EQ(rows[i].time_to_target_s, threads[i].time_to_target_s);
    EXPECT_EQ(rows[i].diverged, threads[i].diverged);
  }
}

TEST(RemoteItems, WhichSpecsHaveRemoteItems) {
  EXPECT_TRUE(HasRemoteItems({{"kind", "sweep"}}));
  EXPECT_TRUE(HasRemoteItems({{"kind", "evolve"}, {"task", "stand"}}));
  EXPECT_FALSE(HasRemoteItems({{"kind", "evolve"}, {"problem", "rastrigin"}}));
  EXPECT_FALSE(HasRemoteItems({{"kind", "simulate"}}));
  EXPECT_FALSE(HasRemoteItems(json::array()));
}

// --- the server's MPI launch, with stand-in launchers ------------------------------------------

TEST(MpiLaunch, SplitsCommandLinesLikeAShell) {
  using mpi::SplitCommandLine;
  EXPECT_EQ(SplitCommandLine("  mpirun  -np 3\t--oversubscribe "),
            (std::vector<std::string>{"mpirun", "-np", "3", "--oversubscribe"}));
  EXPECT_EQ(SplitCommandLine(R"(env A='x y' "B=\"q\"" C=a\ b '')"),
            (std::vector<std::string>{"env", "A=x y", "B=\"q\"", "C=a b", ""}));
  EXPECT_TRUE(SplitCommandLine("").empty());
  EXPECT_THROW(SplitCommandLine("mpirun 'oops"), std::invalid_argument);
}

TEST(MpiLaunch, ConfigurationErrorsNameTheOption) {
  const auto message = [](const mpi::MpiLaunchConfig& c) {
    try {
      mpi::ValidateMpiLaunch(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message({"sh -c true", "", ""}), "(accepted)");
  EXPECT_NE(message({"no-such-mpirun-here -np 3", "", ""}).find("--mpi-launch: 'no-such-mpirun"),
            std::string::npos);
  EXPECT_NE(message({"", "", ""}).find("--mpi-launch: empty"), std::string::npos);
  EXPECT_NE(message({"mpirun 'x", "", ""}).find("unterminated"), std::string::npos);
  EXPECT_NE(message({"sh", "/no/such/hostfile", ""}).find("--mpi-hostfile /no/such/hostfile"),
            std::string::npos);
}

class MpiLaunchRun : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("hexapod_mpi_launch_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    ctx_.out_dir = dir_;
    ctx_.workers = 2;
    ctx_.progress = [this](double f, std::string_view m) {
      progress_.emplace_back(f, std::string(m));
    };
  }
  void TearDown() override { fs::remove_all(dir_); }
  // A launcher that is a shell script: `sh -c SCRIPT sh PROGRAM run SPEC --out DIR ...`, so
  // $5 is the job's directory.
  mpi::MpiLaunchConfig Script(const std::string& script) {
    return {"sh -c '" + script + "' sh", "", "/bin/true"};
  }
  std::string Log() const {
    std::ifstream in(dir_ / "mpi.log");
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  fs::path dir_;
  JobContext ctx_;
  std::vector<std::pair<double, std::string>> progress_;
};

TEST_F(MpiLaunchRun, CommandLineCarriesTheJob) {
  ctx_.resume = true;
  const auto words =
      mpi::MpiLaunchCommand({"sh -x", dir_ / "hosts", "/bin/true"}, "spec.json", ctx_);
  ASSERT_GE(words.size(), 12u);
  // Found on PATH, so that exec needs no search.
  EXPECT_TRUE(fs::path(words[0]).is_absolute() && words[0].ends_with("/sh")) << words[0];
  EXPECT_EQ(words[1], "-x");
  EXPECT_EQ(words[2], "--hostfile");
  EXPECT_EQ(words[3], (dir_ / "hosts").string());
  EXPECT_EQ(words[4], "/bin/true");
  EXPECT_EQ(words[5], "run");
  EXPECT_EQ(words[6], fs::absolute("spec.json").string());
  EXPECT_EQ(std::vector<std::string>(words.begin() + 7, words.end()),
            (std::vector<std::string>{"--out", dir_.string(), "--workers", "2", "--progress-json",
                                      "--stdin-cancel", "--resume"}));
}

TEST_F(MpiLaunchRun, ProgressResultAndArtifactsAreCollected) {
  // The stand-in launcher prints a progress line and a plain one, and "writes" the result.
  std::ofstream(dir_ / "fake.json")
      << R"({"job": {"kind": "sweep", "spec": {"kind": "sweep", "init": ["/abs/model.json"]},)"
      << R"( "artifacts": [{"name": "sweep.csv", "content_type": "text/csv", "role": "data"}]},)"
      << R"( "pairs": 4})";
  const auto outcome = mpi::RunJobOnMpi(
      Script(R"(printf "%s\n" "{\"progress\": 0.5, \"message\": \"half\"}"; echo plain; )"
             R"(echo "$2 $4" >&2; cp "$5/fake.json" "$5/result.json")"),
      {{"kind", "sweep"}, {"init", {"model:abc"}}}, ctx_);
  EXPECT_EQ(outcome.result["pairs"], 4);
  // The result names the references as submitted, in the file too.
  EXPECT_EQ(outcome.result["job"]["spec"]["init"], json::array({"model:abc"}));
  std::ifstream in(dir_ / "result.json");
  EXPECT_EQ(json::parse(in)["job"]["spec"]["init"], json::array({"model:abc"}));
  ASSERT_EQ(outcome.artifacts.size(), 3u);
  EXPECT_EQ(outcome.artifacts[0].name, "sweep.csv");
  EXPECT_EQ(outcome.artifacts[1].name, "result.json");
  EXPECT_EQ(outcome.artifacts[2].name, "mpi.log");
  EXPECT_EQ(outcome.artifacts[2].role, "log");
  ASSERT_GE(progress_.size(), 2u);
  EXPECT_EQ(progress_.back(), (std::pair<double, std::string>{0.5, "half"}));
  const std::string log = Log();
  EXPECT_NE(log.find("plain\n"), std::string::npos) << log;
  EXPECT_NE(log.find("run --out"), std::string::npos) << log;  // its stderr
  EXPECT_TRUE(log.starts_with("$ /")) << "the command line is logged first";
  EXPECT_EQ(log.find("\n{\"progress\""), std::string::npos) << "progress lines are not logged";
  // The child read the spec with resolved references (none here: no resolver) from the job dir.
  EXPECT_TRUE(fs::exists(dir_ / ".mpi-spec.json"));
}

TEST_F(MpiLaunchRun, ExitCodesMapToRunJobsErrors) {
  try {
    mpi::RunJobOnMpi(Script("echo \"hexapod run: spec.json: /kp: bad\" >&2; exit 2"),
                     {{"kind", "sweep"}}, ctx_);
    ADD_FAILURE() << "exit 2 accepted";
  } catch (const JobInputError& e) {
    EXPECT_STREQ(e.what(), "hexapod run: spec.json: /kp: bad");
  }
  try {
    mpi::RunJobOnMpi(Script("echo \"mpirun noticed that process rank 1 exited\" >&2; exit 1"),
                     {{"kind", "sweep"}}, ctx_);
    ADD_FAILURE() << "exit 1 accepted";
  } catch (const JobInputError&) {
    ADD_FAILURE() << "exit 1 is not bad input";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("exited with 1"), std::string::npos) << m;
    EXPECT_NE(m.find("mpirun noticed that process rank 1"), std::string::npos) << m;
  }
  EXPECT_THROW(mpi::RunJobOnMpi(Script("kill -9 $$"), {{"kind", "sweep"}}, ctx_),
               std::runtime_error);
  // Success without a result is a failure, not a crash.
  EXPECT_THROW(mpi::RunJobOnMpi(Script("true"), {{"kind", "sweep"}}, ctx_), std::runtime_error);
}

TEST_F(MpiLaunchRun, CancelTellsTheLaunchOnItsStdin) {
  CancelToken cancel{false};
  ctx_.cancel = &cancel;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    cancel = true;
  });
  const auto t0 = std::chrono::steady_clock::now();
  // The stand-in reads its stdin as rank 0 does, and leaves what it read (as rank 0 writes its
  // checkpoint) before it ends.
  EXPECT_THROW(mpi::RunJobOnMpi(Script(R"(read line; echo "$line" > "$5/mark"; exit 1)"),
                                {{"kind", "sweep"}}, ctx_),
               JobCancelled);
  canceller.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  std::ifstream mark(dir_ / "mark");
  std::string line;
  EXPECT_TRUE(std::getline(mark, line));
  EXPECT_EQ(line, "cancel");
}

}  // namespace
}  // namespace hexapod::jobs
