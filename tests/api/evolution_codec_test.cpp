// Tests for api/evolution_codec: optimiser states, specs and checkpoints as JSON, the output
// files, and a run interrupted and resumed through its checkpoint file.

#include "api/evolution_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "api/lcnn_codec.hpp"

namespace hexapod::api {
namespace {

std::string Slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh, empty directory under the test temp dir.
std::filesystem::path FreshDir(const std::string& name) {
  const auto dir = std::filesystem::path(testing::TempDir()) / ("evolution_codec_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

RobotEvolutionSpec SmallSpec() {
  RobotEvolutionSpec spec;
  spec.optimizer = "study-ga";
  spec.joints = {JointIndex(0, JointKind::kHip2), JointIndex(3, JointKind::kKnee)};
  spec.random_shape.clusters = 2;
  spec.seconds = 0.3;
  spec.final_window_s = 0.1;
  spec.generations = 6;
  spec.seed = 5;
  spec.checkpoint_every = 2;
  spec.ga.crossover = Crossover::kAny;
  return spec;
}

TEST(EvolutionCodec, OptimizerStateRoundTripsNonFiniteNumbersExactly) {
  OptimizerState s;
  s.kind = "cmaes";
  s.rng_engine = "1 2 3";
  s.values["a"] = {0.1, -0.0, 1e-300, INFINITY, -INFINITY, 1.0 / 3.0};
  s.values["nan"] = {std::nan("")};
  const OptimizerState back = OptimizerStateFromJson(nlohmann::json::parse(ToJson(s).dump()));
  EXPECT_EQ(back.kind, "cmaes");
  EXPECT_EQ(back.rng_engine, "1 2 3");
  EXPECT_EQ(back.values.at("a"), s.values.at("a"));
  EXPECT_TRUE(std::isnan(back.values.at("nan")[0]));
  EXPECT_THROW(OptimizerStateFromJson({{"kind", "de"}}), CodecError);
}

TEST(EvolutionCodec, SpecRoundTripsWithItsStartingModels) {
  RobotEvolutionSpec spec = SmallSpec();
  spec.task = EvolutionTask::kWalk;
  spec.ga.freeze_at = 0.8;
  spec.ga.mutation = MutationDraw::kFloored;
  spec.scenario.preset = "study";
  spec.walk_fitness = WalkFitness::kUpright;
  spec.init[spec.joints[1]] = {RandomLcnnModel(spec.random_shape, spec.joints[1], 3),
                               RandomLcnnModel(spec.random_shape, spec.joints[1], 4)};
  const nlohmann::json j = ToJson(spec);
  const RobotEvolutionSpec back = RobotEvolutionSpecFromJson(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(ToJson(back), j);
  EXPECT_EQ(back.task, EvolutionTask::kWalk);
  EXPECT_EQ(back.joints, spec.joints);
  EXPECT_EQ(back.ga.crossover, Crossover::kAny);
  EXPECT_EQ(back.walk_fitness, WalkFitness::kUpright);
  EXPECT_EQ(*back.ga.freeze_at, 0.8);
  ASSERT_EQ(back.init.at(spec.joints[1]).size(), 2u);
  EXPECT_EQ(back.init.at(spec.joints[1])[1].net.params(),
            spec.init.at(spec.joints[1])[1].net.params());
  nlohmann::json bad = j;
  bad["joints"] = {"leg9.hip1"};
  EXPECT_THROW(RobotEvolutionSpecFromJson(bad), CodecError);
  bad = j;
  bad["optimizer"] = "pso";
  EXPECT_THROW(RobotEvolutionSpecFromJson(bad), CodecError);
  bad = j;
  bad["walk_fitness"] = "speed";
  EXPECT_THROW(RobotEvolutionSpecFromJson(bad), CodecError);
  // A spec saved before walk_fitness existed ran (and resumes with) the distance fitness.
  nlohmann::json old = j;
  old.erase("walk_fitness");
  EXPECT_EQ(RobotEvolutionSpecFromJson(old).walk_fitness, WalkFitness::kDistance);
  spec.score = [](const RobotTrial&, const RobotReference&, const std::vector<int>& joints) {
    return RobotScore{0.0, std::vector<double>(joints.size(), 0.0)};
  };
  EXPECT_THROW(ToJson(spec), CodecError);
}

TEST(EvolutionCodec, ResumedThroughTheCheckpointFileEqualsAnUninterruptedRun) {
  const RobotEvolutionSpec spec = SmallSpec();
  const auto whole_dir = FreshDir("whole");
  const EvolutionDirectoryRun whole = RunEvolutionInDirectory(spec, whole_dir, {});
  ASSERT_FALSE(whole.result.cancelled);

  RobotEvolutionSpec half = spec;
  half.generations = 3;
  const auto split_dir = FreshDir("split");
  RunEvolutionInDirectory(half, split_dir, {});
  const EvolutionCheckpointFile saved = LoadEvolutionCheckpoint(split_dir / "checkpoint.json");
  EXPECT_EQ(saved.checkpoint.generation, 3);
  EXPECT_EQ(saved.checkpoint.history.size(), 3u);
  EvolutionDirectoryOptions resume;
  resume.resume = true;
  const EvolutionDirectoryRun resumed = RunEvolutionInDirectory(spec, split_dir, resume);
  EXPECT_EQ(resumed.spec.generations, 6);

  EXPECT_EQ(Slurp(whole_dir / "history.csv"), Slurp(split_dir / "history.csv"));
  for (const char* joint : {"leg0.hip2", "leg3.knee"}) {
    const auto path = std::filesystem::path("models") / (std::string(joint) + ".json");
    EXPECT_EQ(Slurp(whole_dir / path), Slurp(split_dir / path)) << joint;
  }
  EXPECT_EQ(whole.result.best_score.global, resumed.result.best_score.global);
}

TEST(EvolutionCodec, OutputFiles) {
  const auto dir = FreshDir("outputs");
  EvolutionDirectoryOptions options;
  options.created_by = "test";
  const EvolutionDirectoryRun run = RunEvolutionInDirectory(SmallSpec(), dir, options);
  EXPECT_EQ(run.outputs.size(), 4u);  // two models, history.csv, summary.json

  const std::string csv = Slurp(dir / "history.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "generation,best,mean,evaluations,best_distance_m,best_fell,leg0.hip2,leg3.knee");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 7);

  const nlohmann::json summary = nlohmann::json::parse(Slurp(dir / "summary.json"));
  for (const char* key : {"best_fitness", "distance_m", "evaluations", "wall_s", "seed", "spec",
                          "joint_fitness", "reached_target", "fell"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["seed"], 5);
  EXPECT_EQ(summary["evaluations"], 7);

  // A model file is an ordinary LCNN model file plus its evolution record.
  const LcnnModel m = LoadLcnnModel((dir / "models" / "leg3.knee.json").string());
  EXPECT_EQ(m.joint, "leg3.knee");
  EXPECT_EQ(m.provenance.seed, 5u);
  EXPECT_EQ(m.provenance.created_by, "test");
  const nlohmann::json doc = nlohmann::json::parse(Slurp(dir / "models" / "leg3.knee.json"));
  EXPECT_EQ(doc["evolution"]["generations"], 6);
  EXPECT_EQ(doc["evolution"]["seed"], 5);
  EXPECT_TRUE(doc["evolution"]["fitness"].is_number());

  EXPECT_THROW(LoadEvolutionCheckpoint(dir / "missing.json"), CodecError);
  std::ofstream(dir / "bad.json") << "{\"format\": \"something else\"}";
  EXPECT_THROW(LoadEvolutionCheckpoint(dir / "bad.json"), CodecError);
}

}  // namespace
}  // namespace hexapod::api
