#include "sim/engine/training_data.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "sim/control/lcnn_controller.hpp"

namespace hexapod {
namespace {

std::vector<double> Numbers(const std::string& line) {
  std::vector<double> v;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
  return v;
}

TEST(TrainingData, RowsPairEachControllersInputsWithItsTorque) {
  Scenario scenario;
  Simulation sim(scenario);
  Simulation twin(scenario);  // stepped alongside to know what the controllers saw
  std::ostringstream out;
  TrainingDataRecorder recorder(out);
  std::vector<std::array<double, kLcnnMaxInputs>> leg3_inputs;
  std::vector<double> leg3_knee_torque;
  for (int k = 0; k < 200; ++k) {
    leg3_inputs.push_back(LcnnInputs(LegInput(twin.sensors(), 3, scenario.physics.dt_s)));
    twin.Step();
    leg3_knee_torque.push_back(twin.sensors().applied_torque[JointIndex(3, JointKind::kKnee)]);
    ASSERT_TRUE(recorder.StepAndRecord(sim));
  }
  recorder.Flush();
  EXPECT_EQ(recorder.rows(), 200);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  const auto columns = TrainingDataColumns();
  EXPECT_EQ(columns.size(), 1u + 18u * 10u);
  const auto col = [&](const std::string& name) {
    return std::find(columns.begin(), columns.end(), name) - columns.begin();
  };
  const auto in0 = col("leg3_knee_in0");
  const auto torque = col("leg3_knee_torque_nm");
  for (int k = 0; std::getline(in, line); ++k) {
    const auto v = Numbers(line);
    ASSERT_EQ(v.size(), columns.size());
    EXPECT_DOUBLE_EQ(v[0], k * scenario.physics.dt_s);
    for (int i = 0; i < kLcnnMaxInputs; ++i) EXPECT_EQ(v[in0 + i], leg3_inputs[k][i]) << k;
    EXPECT_EQ(v[torque], leg3_knee_torque[k]) << k;
  }
}

// With a teacher (DAgger), rows carry the teacher's torque: identical to the applied one on
// joints the teacher also drives, the PID's answer on the joint a different controller drives.
TEST(TrainingData, ATeacherLabelsTheStatesAnotherControllerVisits) {
  Scenario scenario;
  Simulation sim(scenario);
  const int driven = JointIndex(2, JointKind::kHip1);
  sim.controllers().RequestSwap(driven, std::make_unique<PidController>(PidGains{2, 0, 0, {}, {}}));
  std::ostringstream out;
  TrainingDataRecorder recorder(out, ControllerSet(PresetGains("default")));
  std::vector<std::array<double, kJointCount>> applied;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(recorder.StepAndRecord(sim));
    applied.push_back(sim.sensors().applied_torque);
  }
  recorder.Flush();
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  const auto columns = TrainingDataColumns();
  const auto torque_col = [&](int joint) {
    return std::find(columns.begin(), columns.end(),
                     JointName(joint).replace(4, 1, "_") + "_torque_nm") -
           columns.begin();
  };
  int differing = 0;
  for (int k = 0; std::getline(in, line); ++k) {
    const auto v = Numbers(line);
    for (int j = 0; j < kJointCount; ++j) {
      if (j == driven) {
        differing += v[torque_col(j)] != applied[k][j];
      } else {
        EXPECT_EQ(v[torque_col(j)], applied[k][j]) << JointName(j) << " step " << k;
      }
    }
  }
  EXPECT_GT(differing, 250);  // the weak PID's torques are not what was recorded
}

}  // namespace
}  // namespace hexapod
