#include "api/lcnn_codec.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "sim/control/lcnn_controller.hpp"

namespace hexapod {
namespace {

LcnnModel RandomModel(int inputs, int clusters, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LcnnShape shape{inputs, clusters, 6.0};
  Eigen::MatrixXd p(shape.RowsPerCluster(), clusters);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = u(rng);
  LcnnModel m;
  m.net = Lcnn(shape, p);
  m.scaling.in_offset = Eigen::VectorXd::Constant(inputs, 0.1);
  m.scaling.in_scale = Eigen::VectorXd::Constant(inputs, 0.05);
  m.scaling.out_offset = -0.3;
  m.scaling.out_scale = 2.5;
  m.joint = "leg1.hip1";
  m.provenance.seed = 7;
  m.provenance.data_sha256 = "abc";
  return m;
}

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("hexapod_test_" + name)).string();
}

TEST(LcnnCodec, SaveAndLoadGiveTheSameOutputsBitForBit) {
  const LcnnModel m = RandomModel(6, 16, 1);
  const std::string path = TempPath("model.json");
  api::SaveLcnnModel(m, path);
  const LcnnModel back = api::LoadLcnnModel(path);
  EXPECT_EQ(back.net.params(), m.net.params());
  EXPECT_EQ(back.scaling.in_scale, m.scaling.in_scale);
  EXPECT_EQ(back.joint, "leg1.hip1");
  EXPECT_EQ(back.provenance.seed, 7u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int i = 0; i < 100; ++i) {
    double x[6];
    for (double& v : x) v = u(rng);
    EXPECT_EQ(back.Predict(x), m.Predict(x));
  }
  std::filesystem::remove(path);
}

TEST(LcnnCodec, RefusesCorruptModels) {
  const nlohmann::json good = api::ToJson(RandomModel(6, 4, 2));
  auto expect_refused = [&](nlohmann::json j, const std::string& needle) {
    try {
      api::LcnnModelFromJson(j);
      FAIL() << "accepted a model with " << needle;
    } catch (const api::CodecError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto j = good;
  j["format"] = "something-else";
  expect_refused(j, "model.format");
  j = good;
  j["version"] = 99;
  expect_refused(j, "model.version");
  j = good;
  j["params"].erase(j["params"].begin());
  expect_refused(j, "model.params");
  j = good;
  j["params"][3][1] = "x";
  expect_refused(j, "model.params[3][1]");
  j = good;
  j["params"][0].push_back(1.0);
  expect_refused(j, "model.params[0]");
  j = good;
  j["architecture"]["slope"] = 1.0;  // below the slope at which clusters switch on
  expect_refused(j, "model.architecture");
  j = good;
  j["scaling"]["in_scale"] = {1, 2};
  expect_refused(j, "model.scaling.in_scale");
  j = good;
  j.erase("joint");
  expect_refused(j, "joint");

  const std::string path = TempPath("broken.json");
  std::ofstream(path) << "{\"format\": \"hexapod-lcnn-model\", ";  // truncated
  try {
    api::LoadLcnnModel(path);
    FAIL();
  } catch (const api::CodecError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
  EXPECT_THROW(api::LoadLcnnModel(TempPath("missing.json")), api::CodecError);
}

TEST(LcnnCodec, NonFiniteWeightsAreRefused) {
  LcnnModel m = RandomModel(6, 4, 3);
  nlohmann::json j = api::ToJson(m);
  j["params"][0][0] = nullptr;  // how JSON writers spell NaN
  EXPECT_THROW(api::LcnnModelFromJson(j), api::CodecError);
}

TEST(LcnnController, RegistryLoadsModelFiles) {
  api::RegisterLcnnControllerKind();
  const std::string path = TempPath("controller.json");
  api::SaveLcnnModel(RandomModel(6, 4, 4), path);
  auto c = ControllerRegistry::Instance().Create("lcnn", path, 3);
  EXPECT_EQ(c->Kind(), "lcnn");
  EXPECT_THROW(ControllerRegistry::Instance().Create("lcnn", TempPath("nope.json"), 3),
               std::invalid_argument);
  EXPECT_THROW(ControllerRegistry::Instance().Create("lcnn", "", 3), std::invalid_argument);
  std::filesystem::remove(path);
}

TEST(LcnnController, FeedsTheLegStateInDegreesAndNewtons) {
  JointInput in;
  in.leg_angle = {DegToRad(10), DegToRad(20), DegToRad(30)};
  in.leg_rate = {DegToRad(1), DegToRad(2), DegToRad(3)};
  in.foot_force = {1.5, -2.5, 30.0};
  in.target = 123.0;  // never an input
  const auto x = LcnnInputs(in);
  const std::array<double, 9> expected = {10, 20, 30, 1.5, -2.5, 30.0, 1, 2, 3};
  for (int i = 0; i < 9; ++i) EXPECT_NEAR(x[i], expected[i], 1e-12) << i;

  const LcnnModel m = RandomModel(6, 4, 5);
  LcnnController c(m);
  EXPECT_EQ(c.Update(in), m.Predict(x.data()));
  const auto clone = c.Clone();
  EXPECT_EQ(clone->Update(in), c.Update(in));
  EXPECT_THROW(LcnnController(RandomModel(4, 2, 6)), std::invalid_argument);  // 4 inputs
}

}  // namespace
}  // namespace hexapod
