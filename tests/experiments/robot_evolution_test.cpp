// Tests for the robot evolution runner (sim/experiments/robot_evolution.hpp): determinism over
// worker counts, resumption and cancellation, and the fitness of the PID references.

#include "sim/experiments/robot_evolution.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <optional>

namespace hexapod {
namespace {

/// A small, fast spec: three joints on tiny random networks, short simulations.
RobotEvolutionSpec SmallSpec(const std::string& optimizer, EvolutionTask task) {
  RobotEvolutionSpec spec;
  spec.task = task;
  spec.optimizer = optimizer;
  spec.joints = {JointIndex(1, JointKind::kHip1), JointIndex(1, JointKind::kHip2),
                 JointIndex(4, JointKind::kKnee)};
  spec.random_shape.clusters = 2;
  spec.seconds = 0.3;
  spec.final_window_s = 0.1;
  spec.generations = 6;
  spec.population = 6;  // cmaes / de
  spec.seed = 11;
  spec.checkpoint_every = 0;
  return spec;
}

void ExpectSameHistory(const std::vector<GenerationRecord>& a,
                       const std::vector<GenerationRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].generation, b[i].generation);
    EXPECT_EQ(a[i].best, b[i].best) << "round " << i;  // bit for bit
    EXPECT_EQ(a[i].mean, b[i].mean) << "round " << i;
    EXPECT_EQ(a[i].joint_fitness, b[i].joint_fitness) << "round " << i;
    EXPECT_EQ(a[i].evaluations, b[i].evaluations);
    EXPECT_EQ(a[i].best_distance_m, b[i].best_distance_m);
  }
}

void ExpectSameResult(const RobotEvolutionResult& a, const RobotEvolutionResult& b) {
  ExpectSameHistory(a.history, b.history);
  ASSERT_EQ(a.models.size(), b.models.size());
  for (std::size_t i = 0; i < a.models.size(); ++i) {
    EXPECT_EQ(a.models[i].net.params(), b.models[i].net.params());
  }
  EXPECT_EQ(a.best_score.global, b.best_score.global);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(RobotEvolution, SameResultOnOneAndTwoWorkers) {
  for (const std::string optimizer : {"study-ga", "cmaes", "de"}) {
    const RobotEvolutionSpec spec = SmallSpec(optimizer, EvolutionTask::kStand);
    const RobotEvolutionResult one = RunRobotEvolution(spec, 1);
    const RobotEvolutionResult two = RunRobotEvolution(spec, 2);
    SCOPED_TRACE(optimizer);
    ExpectSameResult(one, two);
    ASSERT_EQ(one.history.size(), 6u);
    EXPECT_EQ(one.models.size(), 3u);
    EXPECT_EQ(one.models[0].joint, "leg1.hip1");
    EXPECT_EQ(one.models[0].net.shape().clusters, 2);
    // The best so far never gets worse, and every fitness is in (0, 1].
    for (std::size_t i = 1; i < one.history.size(); ++i) {
      EXPECT_GE(one.history[i].best, one.history[i - 1].best);
    }
    for (double f : one.best_score.joints) {
      EXPECT_GT(f, 0.0);
      EXPECT_LE(f, 1.0);
    }
    const std::int64_t per_round = optimizer == "study-ga" ? 1 : 6;
    EXPECT_EQ(one.evaluations, (optimizer == "study-ga" ? 2 : 6) + 5 * per_round);
  }
}

TEST(RobotEvolution, ResumeEndsWhereAnUninterruptedRunEnds) {
  for (const std::string optimizer : {"study-ga", "cmaes", "de"}) {
    for (EvolutionTask task : {EvolutionTask::kStand, EvolutionTask::kWalk}) {
      SCOPED_TRACE(optimizer + " " + std::string(EvolutionTaskName(task)));
      RobotEvolutionSpec spec = SmallSpec(optimizer, task);
      const RobotEvolutionResult whole = RunRobotEvolution(spec, 2);

      RobotEvolutionSpec half = spec;
      half.generations = 3;
      std::optional<RobotEvolutionCheckpoint> saved;
      RobotEvolutionHooks hooks;
      hooks.checkpoint = [&](const RobotEvolutionCheckpoint& cp) { saved = cp; };
      RunRobotEvolution(half, 1, hooks);
      ASSERT_TRUE(saved.has_value());
      EXPECT_EQ(saved->generation, 3);

      RobotEvolutionHooks resume;
      resume.resume = &*saved;
      const RobotEvolutionResult resumed = RunRobotEvolution(spec, 2, resume);
      ExpectSameResult(whole, resumed);
    }
  }
}

TEST(RobotEvolution, CancelCheckpointsTheLastCompleteRound) {
  RobotEvolutionSpec spec = SmallSpec("de", EvolutionTask::kStand);
  spec.checkpoint_every = 2;
  const RobotEvolutionResult whole = RunRobotEvolution(spec, 1);

  CancelToken cancel{false};
  std::vector<int> checkpoints;
  std::optional<RobotEvolutionCheckpoint> last;
  RobotEvolutionHooks hooks;
  hooks.cancel = &cancel;
  hooks.progress = [&](const EvolutionProgress& p) {
    if (p.generation == 3) cancel = true;  // as a Ctrl-C would, between two rounds
  };
  hooks.checkpoint = [&](const RobotEvolutionCheckpoint& cp) {
    checkpoints.push_back(cp.generation);
    last = cp;
  };
  const RobotEvolutionResult stopped = RunRobotEvolution(spec, 2, hooks);
  EXPECT_TRUE(stopped.cancelled);
  EXPECT_EQ(stopped.generations_done, 3);
  EXPECT_EQ(checkpoints, (std::vector<int>{2, 3}));

  RobotEvolutionHooks resume;
  resume.resume = &*last;
  ExpectSameResult(whole, RunRobotEvolution(spec, 1, resume));
}

TEST(RobotEvolution, StopsAtTheTargetAndRefusesBadSpecs) {
  RobotEvolutionSpec spec = SmallSpec("study-ga", EvolutionTask::kStand);
  spec.target = 0.0;  // anything standing reaches it
  const RobotEvolutionResult r = RunRobotEvolution(spec, 1);
  if (!r.best_trial.fell) {
    EXPECT_TRUE(r.reached);
    EXPECT_EQ(r.generations_done, 1);
  }
  RobotEvolutionSpec bad = SmallSpec("pso", EvolutionTask::kStand);
  EXPECT_THROW(RunRobotEvolution(bad, 1), std::invalid_argument);
  bad = SmallSpec("de", EvolutionTask::kStand);
  bad.joints = {3, 2};
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = SmallSpec("de", EvolutionTask::kStand);
  bad.scenario.physics.solver = Solver::kQuick;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = SmallSpec("de", EvolutionTask::kStand);
  bad.init[JointIndex(0, JointKind::kHip1)] = {RandomLcnnModel(bad.random_shape, 0, 1)};
  EXPECT_THROW(bad.Validate(), std::invalid_argument);  // not an evolved joint
}

TEST(RobotEvolution, StartsFromGivenModels) {
  RobotEvolutionSpec spec = SmallSpec("study-ga", EvolutionTask::kStand);
  spec.generations = 1;  // only the starting pair
  LcnnShape shape;
  shape.clusters = 3;
  for (int j : spec.joints) spec.init[j] = {RandomLcnnModel(shape, j, 100 + j)};
  const RobotEvolutionResult r = RunRobotEvolution(spec, 1);
  ASSERT_EQ(r.models.size(), 3u);
  // The evolved networks keep the starts' shape; one of the pair is the given model itself.
  EXPECT_EQ(r.models[1].net.shape().clusters, 3);
  const Eigen::MatrixXd given = spec.init.at(spec.joints[1])[0].net.params();
  EXPECT_LT((r.models[1].net.params() - given).cwiseAbs().maxCoeff(), spec.init_spread + 1e-12);
  EXPECT_EQ(r.models[1].provenance.seed, spec.seed);
}

TEST(RobotEvolution, PidReferencesScoreWell) {
  // Standing on PIDs, every joint settles within a few degrees of its target (the six-foot
  // stance is statically indeterminate: friction pins the feet and the joints never all reach
  // their targets), which scores above the 0.9 standing target.
  RobotEvolutionSpec stand;
  const RobotReference s = RunRobotReference(stand);
  EXPECT_FALSE(s.pid.fell);
  EXPECT_FALSE(s.pid.diverged);
  for (int j = 0; j < kJointCount; ++j) EXPECT_LT(s.pid.error_deg[j], 5.0) << JointName(j);
  const RobotScore pid_stand = DefaultRobotScore(EvolutionTask::kStand, s.pid, s, stand.Joints());
  for (double f : pid_stand.joints) EXPECT_GT(f, 0.93);

  // Walking on PIDs: forward, the corner legs' Hip-1 stroke (≈ 20° a half-cycle; the middle
  // legs' barely move) and every foot moves forward in the air and back on the ground.
  RobotEvolutionSpec walk;
  walk.task = EvolutionTask::kWalk;
  walk.seconds = 5.0;
  const RobotReference w = RunRobotReference(walk);
  EXPECT_GT(w.pid.distance_m, 0.3);
  EXPECT_FALSE(w.pid.fell);
  for (int leg = 0; leg < kLegCount; ++leg) {
    if (leg != 2 && leg != 5) {
      EXPECT_GT(w.pid.sub_fitness[JointIndex(leg, JointKind::kHip1)], 100.0) << leg;
    }
    EXPECT_GT(w.pid.sub_fitness[JointIndex(leg, JointKind::kHip2)], 0.2) << leg;
  }
  // Scored against itself, the PID walk gets 1 on every joint.
  const RobotScore self = DefaultRobotScore(EvolutionTask::kWalk, w.pid, w, walk.Joints());
  for (double f : self.joints) EXPECT_DOUBLE_EQ(f, 1.0);
  EXPECT_DOUBLE_EQ(self.global, w.pid.distance_m);
}

TEST(RobotEvolution, DefaultScoreRules) {
  RobotTrial t;
  t.error_deg.fill(RadToDeg(1.0));
  t.error_deg[3] = 0.0;
  const RobotScore s = DefaultRobotScore(EvolutionTask::kStand, t, {}, {3, 4});
  ASSERT_EQ(s.joints.size(), 2u);
  EXPECT_DOUBLE_EQ(s.joints[0], 1.0);
  EXPECT_NEAR(s.joints[1], 0.5, 1e-15);
  EXPECT_NEAR(s.global, 0.75, 1e-15);
  t.fell = true;
  EXPECT_NEAR(DefaultRobotScore(EvolutionTask::kStand, t, {}, {3, 4}).global, 0.375, 1e-15);
  t.diverged = true;
  EXPECT_DOUBLE_EQ(DefaultRobotScore(EvolutionTask::kWalk, t, {}, {3}).global, -1.0);
}

TEST(RobotEvolution, UprightWalkFitnessCountsOnlyTheDistanceBeforeAFall) {
  RobotTrial t;
  t.distance_m = 7.9;  // tumbled forward
  t.upright_distance_m = 2.0;
  t.seconds_run = 20.0;
  t.upright_s = 5.0;
  t.fell = true;
  EXPECT_DOUBLE_EQ(DefaultRobotScore(EvolutionTask::kWalk, t, {}, {3}).global, 3.95);
  RobotReference pid;
  pid.pid.sub_fitness.fill(1.0);
  t.sub_fitness.fill(1.0);
  const RobotScore up = DefaultRobotScore(EvolutionTask::kWalk, t, pid, {3}, WalkFitness::kUpright);
  EXPECT_DOUBLE_EQ(up.global, 0.5);
  EXPECT_DOUBLE_EQ(up.joints.at(0), 0.25);  // the joints' fitness scaled by the same share
  EXPECT_DOUBLE_EQ(DefaultRobotScore(EvolutionTask::kWalk, t, pid, {3}).joints.at(0), 0.5);
  t.fell = false;
  t.upright_distance_m = t.distance_m = 1.5;
  t.upright_s = t.seconds_run;
  EXPECT_DOUBLE_EQ(
      DefaultRobotScore(EvolutionTask::kWalk, t, {}, {3}, WalkFitness::kUpright).global, 1.5);
  EXPECT_EQ(ParseWalkFitness(WalkFitnessName(WalkFitness::kUpright)), WalkFitness::kUpright);
  EXPECT_THROW(ParseWalkFitness("speed"), std::invalid_argument);
}

TEST(RobotEvolution, TrialMeasuresTheDistanceUpToTheFirstFall) {
  // Every joint limp on a zero network: the robot drops onto its body at once.
  RobotEvolutionSpec spec;
  spec.task = EvolutionTask::kWalk;
  spec.seconds = 1.0;
  std::vector<LcnnModel> limp;
  for (int j = 0; j < kJointCount; ++j) {
    LcnnModel m = RandomLcnnModel(spec.random_shape, j, 1);
    m.net.params().setZero();
    limp.push_back(m);
  }
  const RobotTrial fallen = RunRobotTrial(spec, limp);
  ASSERT_TRUE(fallen.fell);
  EXPECT_NE(fallen.upright_distance_m, fallen.distance_m);
  EXPECT_LT(std::abs(fallen.upright_distance_m), 0.05);
  EXPECT_LT(fallen.upright_s, 0.5);
  EXPECT_EQ(fallen.seconds_run, 1.0);
  // The PID walk does not fall: all of its distance counts.
  const RobotTrial pid = RunRobotTrial(spec, {});
  ASSERT_FALSE(pid.fell);
  EXPECT_EQ(pid.upright_distance_m, pid.distance_m);
  EXPECT_EQ(pid.upright_s, 1.0);
}

}  // namespace
}  // namespace hexapod
