// The standing and walking goals, on the shipped models, all 18 joints on LCNNs:
// tests/testdata/evolved_stand (docs/experiments/evolve_stand.sh) stands 5 s with every joint's
// standing fitness ≥ 0.9 and no fall; tests/testdata/evolved_walk (docs/experiments/
// evolve_walk.sh) walks a 20 s flat-ground trial without a fall, more than half as far as the
// default PID gait — measured by the evolution's own trial and scoring code.

#include <gtest/gtest.h>

#include "api/lcnn_codec.hpp"
#include "sim/evolve/fitness.hpp"
#include "sim/experiments/robot_evolution.hpp"

namespace hexapod {
namespace {

// The 18 models of tests/testdata/DIR, in joint order.
std::vector<LcnnModel> ShippedModels(const std::string& dir) {
  std::vector<LcnnModel> models;
  for (int j = 0; j < kJointCount; ++j) {
    models.push_back(api::LoadLcnnModel(std::string(HEXAPOD_SOURCE_DIR) + "/tests/testdata/" + dir +
                                        "/" + JointName(j) + ".json"));
  }
  return models;
}

TEST(EvolvedRobots, ShippedModelsAreOnePerJoint) {
  for (const char* dir : {"evolved_stand", "evolved_walk"}) {
    const std::vector<LcnnModel> models = ShippedModels(dir);
    for (int j = 0; j < kJointCount; ++j) {
      // A model trained for another joint would load and run, but is not what was evolved.
      EXPECT_EQ(models[j].joint, JointName(j)) << dir;
      EXPECT_EQ(models[j].net.shape().inputs, 6) << dir << " " << JointName(j);
    }
  }
}

// The evolution's own trial of `task` (default scenario and duration) on tests/testdata/DIR,
// checked to run its whole time without diverging or falling.
RobotTrial ShippedTrial(EvolutionTask task, const std::string& dir, double seconds) {
  RobotEvolutionSpec spec;
  spec.task = task;
  EXPECT_DOUBLE_EQ(spec.Seconds(), seconds);
  const RobotTrial trial = RunRobotTrial(spec, ShippedModels(dir));
  EXPECT_FALSE(trial.diverged) << dir;
  EXPECT_FALSE(trial.fell) << dir;
  EXPECT_DOUBLE_EQ(trial.seconds_run, seconds) << dir;
  return trial;
}

TEST(EvolvedStand, AllEighteenJointsOnLcnnsStandFiveSeconds) {
  // Stand, 5 s, the errors of the last 0.5 s.
  const RobotTrial trial = ShippedTrial(EvolutionTask::kStand, "evolved_stand", 5.0);
  const RobotScore score = DefaultRobotScore(EvolutionTask::kStand, trial, RobotReference{},
                                             RobotEvolutionSpec{}.Joints());
  ASSERT_EQ(score.joints.size(), static_cast<std::size_t>(kJointCount));
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_GE(score.joints[j], 0.9) << JointName(j) << ": " << trial.error_deg[j] << "° off";
    // The same figure from the error directly: 0.9 means within 1/9 rad (6.4°).
    EXPECT_NEAR(score.joints[j], StandingJointFitness(DegToRad(trial.error_deg[j])), 1e-12);
  }
}

TEST(EvolvedWalk, AllEighteenJointsOnLcnnsWalkTwentySecondsWithoutAFall) {
  // Flat ground, 0.5 s standing, then the rest of the 20 s.
  const RobotTrial trial = ShippedTrial(EvolutionTask::kWalk, "evolved_walk", 20.0);
  RobotEvolutionSpec spec;
  spec.task = EvolutionTask::kWalk;
  const RobotReference pid = RunRobotReference(spec);
  ASSERT_FALSE(pid.pid.fell);
  EXPECT_GE(trial.distance_m, 0.5 * pid.pid.distance_m)
      << "walked " << trial.distance_m << " m, the PID gait " << pid.pid.distance_m << " m";
  // Without a fall the upright fitness it was evolved by is the whole distance.
  const RobotScore score =
      DefaultRobotScore(spec.task, trial, pid, spec.Joints(), WalkFitness::kUpright);
  EXPECT_DOUBLE_EQ(score.global, trial.distance_m);
}

}  // namespace
}  // namespace hexapod
