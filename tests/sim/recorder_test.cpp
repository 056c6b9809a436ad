#include "sim/engine/recorder.hpp"

#include <gtest/gtest.h>

#include <sstream>

namespace hexapod {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string field; std::getline(ss, field, ',');) out.push_back(field);
  return out;
}

TEST(CsvRecorder, RowsReadBackToTheSimulatedValues) {
  Scenario scenario;
  Simulation sim(scenario);
  std::ostringstream out;
  CsvRecorder recorder(out, 7);
  recorder.Record(sim);
  std::vector<std::array<double, 4>> expected;  // t, body z, leg3 knee angle (deg), leg5 fz
  expected.push_back({0.0, sim.sensors().body_position.z(), RadToDeg(sim.sensors().angle[11]),
                      sim.sensors().foot_force[5].z()});
  while (sim.time_s() < 2.0 && sim.Step()) {
    recorder.Record(sim);
    if (sim.steps() % 7 == 0) {
      expected.push_back({sim.time_s(), sim.sensors().body_position.z(),
                          RadToDeg(sim.sensors().angle[11]), sim.sensors().foot_force[5].z()});
    }
  }
  recorder.Flush();
  EXPECT_EQ(recorder.rows(), static_cast<std::int64_t>(expected.size()));

  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  const auto header = Split(line);
  ASSERT_EQ(header, RecorderColumns());
  const auto col = [&](const std::string& name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  const auto t = col("t_s"), z = col("body_z_m"), knee = col("leg3_knee_angle_deg"),
             fz = col("leg5_fz_n"), phase = col("leg5_phase");
  std::size_t row = 0;
  while (std::getline(in, line)) {
    const auto f = Split(line);
    ASSERT_EQ(f.size(), header.size()) << "row " << row;
    ASSERT_LT(row, expected.size());
    EXPECT_NEAR(std::stod(f[t]), expected[row][0], 5e-7);
    EXPECT_NEAR(std::stod(f[z]), expected[row][1], 5e-7);
    EXPECT_NEAR(std::stod(f[knee]), expected[row][2], 5e-7);
    EXPECT_NEAR(std::stod(f[fz]), expected[row][3], 5e-7);
    EXPECT_TRUE(f[phase] == "stance" || f[phase] == "swing") << f[phase];
    ++row;
  }
  EXPECT_EQ(row, expected.size());
}

TEST(CsvRecorder, RejectsEveryBelowOne) {
  std::ostringstream out;
  EXPECT_THROW(CsvRecorder(out, 0), std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
