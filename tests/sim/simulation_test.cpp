#include "sim/engine/simulation.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "sim/engine/recorder.hpp"

namespace hexapod {
namespace {

// Runs to `seconds` of simulated time; a divergence fails the test.
GaitMetrics RunFor(Simulation& sim, double seconds) {
  const GaitMetrics m = RunWalk(sim, seconds);
  EXPECT_FALSE(sim.divergence().has_value()) << sim.divergence()->reason;
  return m;
}

std::string RecordCsv(const Scenario& scenario, double seconds) {
  Simulation sim(scenario);
  std::ostringstream out;
  {
    CsvRecorder recorder(out);
    recorder.Record(sim);
    while (sim.time_s() < seconds && sim.Step()) recorder.Record(sim);
  }
  return out.str();
}

TEST(Simulation, StandingFeetCarryTheWeight) {
  Scenario s;
  s.walk = false;
  Simulation sim(s);
  const GaitMetrics m = RunFor(sim, 4.0);
  // Averaged over a second the contact forces balance gravity (the body still sways a little).
  std::array<double, kLegCount> mean_fz{};
  int n = 0;
  while (sim.time_s() < 5.0 && sim.Step()) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      EXPECT_TRUE(sim.sensors().foot_contact[leg]) << leg << " at " << sim.time_s();
      mean_fz[leg] += sim.sensors().foot_force[leg].z();
    }
    ++n;
  }
  double fz = 0.0;
  for (double& f : mean_fz) fz += (f /= n);
  EXPECT_NEAR(fz, RobotSpec{}.TotalMassKg() * 9.81, 0.01 * 94.2);
  // dWorldStep shares the load symmetrically: left mirrors right. (Hip-1 = +20° puts every
  // foot forward, so the rear legs carry more than the front ones.)
  EXPECT_NEAR(mean_fz[0], mean_fz[1], 0.05);
  EXPECT_NEAR(mean_fz[2], mean_fz[5], 0.05);
  EXPECT_NEAR(mean_fz[3], mean_fz[4], 0.05);
  EXPECT_GT(mean_fz[3], mean_fz[0]);
  EXPECT_FALSE(m.fell);
  EXPECT_GT(sim.sensors().body_position.z(), 0.08);
}

TEST(Simulation, IdenticalRunsGiveIdenticalCsv) {
  for (Solver solver : {Solver::kStep, Solver::kQuick}) {
    Scenario s;
    s.physics.solver = solver;
    s.physics.seed = 7;
    const std::string a = RecordCsv(s, 3.0);
    const std::string b = RecordCsv(s, 3.0);
    EXPECT_GT(a.size(), 100000u);
    EXPECT_TRUE(a == b) << SolverName(solver) << " runs differ";
  }
}

TEST(Simulation, SwapAppliesAtTheNextStep) {
  Scenario s;
  Simulation sim(s);
  RunFor(sim, 0.2);
  const int joint = JointIndex(2, JointKind::kHip2);
  ASSERT_NE(sim.sensors().applied_torque[joint], 0.0);
  sim.controllers().RequestSwap(joint, std::make_unique<PidController>(PidGains{}));
  EXPECT_NE(sim.sensors().applied_torque[joint], 0.0);  // nothing happens before the step
  ASSERT_TRUE(sim.Step());
  EXPECT_EQ(sim.sensors().applied_torque[joint], 0.0);  // the zero-gain PID drives it now
  EXPECT_NE(sim.sensors().applied_torque[joint + 1], 0.0);
}

TEST(Simulation, StandsUpFromLying) {
  Scenario s;
  s.start = StartPose::kLying;
  s.walk = false;
  Simulation sim(s);
  EXPECT_LT(sim.sensors().body_position.z(), 0.04);
  RunFor(sim, 5.0);
  EXPECT_GT(sim.sensors().body_position.z(), 0.09);
  EXPECT_FALSE(sim.sensors().body_ground_contact);
  // Stable: after a further second it is where it was.
  const Eigen::Vector3d p = sim.sensors().body_position;
  RunFor(sim, 6.0);
  EXPECT_LT((sim.sensors().body_position - p).norm(), 0.005);
}

TEST(Simulation, DivergenceStopsTheRunWithAReason) {
  Scenario s;
  Simulation sim(s);
  sim.controllers().RequestSwap(JointIndex(0, JointKind::kKnee),
                                std::make_unique<PidController>(PidGains{1e7, 0.0, 0.0, {}, {}}));
  bool ran = true;
  for (int i = 0; i < 400 && ran; ++i) ran = sim.Step();
  EXPECT_FALSE(ran);
  ASSERT_TRUE(sim.divergence().has_value());
  EXPECT_FALSE(sim.divergence()->reason.empty());
  const auto steps = sim.steps();
  EXPECT_FALSE(sim.Step());
  EXPECT_EQ(sim.steps(), steps);
}

// The acceptance walk: default preset, 40 s on flat ground.
TEST(Simulation, DefaultPresetWalksStraightAndSteadily) {
  Scenario s;
  Simulation sim(s);
  const GaitMetrics m = RunFor(sim, 40.0);
  EXPECT_GE(m.speed_m_per_min, 3.0);
  EXPECT_LE(m.lateral_drift_m_per_m, 0.1);
  EXPECT_LE(std::abs(m.heading_change_deg), 10.0);
  EXPECT_FALSE(m.fell);
  EXPECT_LE(m.cycle_period_cv, 0.10);
  EXPECT_TRUE(m.time_to_stable_s.has_value());
  EXPECT_GT(sim.gait().swaps(), 20);
}

TEST(Simulation, UprightStanceWalksHigher) {
  Scenario crouch;
  Scenario upright;
  upright.gait.stance_start = {20, 5, 10};
  upright.gait.stance_end = {-20, 5, 10};
  Simulation a(crouch), b(upright);
  const GaitMetrics ma = RunFor(a, 20.0);
  const GaitMetrics mb = RunFor(b, 20.0);
  EXPECT_GT(mb.mean_body_height_m, ma.mean_body_height_m + 0.05);
  EXPECT_GT(mb.distance_m, 0.5);
  EXPECT_FALSE(mb.fell);
}

// Rule 4 seen from outside the gait: when the groups swap, every foot of the group that was
// swinging has touched the ground since it started reaching down.
TEST(Simulation, SwapsHappenOnlyAfterEverySwingFootTouchedDown) {
  Scenario s;
  Simulation sim(s);
  std::array<bool, kLegCount> touched{};
  int swaps = 0;
  GaitStage stage = sim.gait().stage();
  TripodGroup swing = sim.gait().swing_group();
  while (sim.time_s() < 15.0 && sim.Step()) {
    if (!sim.walking()) continue;
    if (sim.gait().swing_group() != swing) {
      for (int leg : kGroupLegs[static_cast<int>(swing)]) {
        EXPECT_TRUE(touched[leg] || sim.sensors().foot_contact[leg])
            << "leg " << leg << " at " << sim.time_s();
      }
      ++swaps;
    }
    if (sim.gait().stage() == GaitStage::kPlace && stage != GaitStage::kPlace) touched.fill(false);
    for (int leg = 0; leg < kLegCount; ++leg)
      touched[leg] = touched[leg] || sim.sensors().foot_contact[leg];
    stage = sim.gait().stage();
    swing = sim.gait().swing_group();
  }
  EXPECT_GT(swaps, 5);
}

}  // namespace
}  // namespace hexapod
