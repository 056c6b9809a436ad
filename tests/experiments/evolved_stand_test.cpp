// The standing goal, on the shipped models: all 18 joints on LCNNs (made by
// docs/experiments/evolve_stand.sh), the robot stands 5 s with every joint's standing fitness
// ≥ 0.9 and no fall — measured by the evolution's own trial and scoring code.

#include <gtest/gtest.h>

#include "api/lcnn_codec.hpp"
#include "sim/evolve/fitness.hpp"
#include "sim/experiments/robot_evolution.hpp"

namespace hexapod {
namespace {

std::vector<LcnnModel> ShippedModels() {
  std::vector<LcnnModel> models;
  for (int j = 0; j < kJointCount; ++j) {
    models.push_back(api::LoadLcnnModel(std::string(HEXAPOD_SOURCE_DIR) +
                                        "/tests/testdata/evolved_stand/" + JointName(j) + ".json"));
  }
  return models;
}

TEST(EvolvedStand, ShippedModelsAreOnePerJoint) {
  const std::vector<LcnnModel> models = ShippedModels();
  for (int j = 0; j < kJointCount; ++j) {
    // A model trained for another joint would load and run, but is not what was evolved.
    EXPECT_EQ(models[j].joint, JointName(j));
    EXPECT_EQ(models[j].net.shape().inputs, 6) << JointName(j);
  }
}

TEST(EvolvedStand, AllEighteenJointsOnLcnnsStandFiveSeconds) {
  RobotEvolutionSpec spec;  // stand, 5 s, the default scenario, the errors of the last 0.5 s
  spec.task = EvolutionTask::kStand;
  ASSERT_DOUBLE_EQ(spec.Seconds(), 5.0);
  const RobotTrial trial = RunRobotTrial(spec, ShippedModels());
  EXPECT_FALSE(trial.diverged);
  EXPECT_FALSE(trial.fell);
  EXPECT_DOUBLE_EQ(trial.seconds_run, 5.0);
  const RobotScore score = DefaultRobotScore(spec.task, trial, RobotReference{}, spec.Joints());
  ASSERT_EQ(score.joints.size(), static_cast<std::size_t>(kJointCount));
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_GE(score.joints[j], 0.9) << JointName(j) << ": " << trial.error_deg[j] << "° off";
    // The same figure from the error directly: 0.9 means within 1/9 rad (6.4°).
    EXPECT_NEAR(score.joints[j], StandingJointFitness(DegToRad(trial.error_deg[j])), 1e-12);
  }
}

}  // namespace
}  // namespace hexapod
