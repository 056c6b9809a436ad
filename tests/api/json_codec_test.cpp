// The JSON codec: gait documents in (partial, strict, with paths in errors), metrics out.

#include "api/json_codec.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace hexapod {
namespace {

using nlohmann::json;

// Expects GaitParamsFromJson(doc) to throw a CodecError whose message contains `path`.
void ExpectCodecError(const json& doc, const std::string& path) {
  try {
    api::GaitParamsFromJson(doc);
    FAIL() << "no CodecError for " << doc.dump();
  } catch (const api::CodecError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos)
        << "message '" << e.what() << "' does not name " << path;
  }
}

void ExpectPointEq(const GaitPoint& a, const GaitPoint& b) {
  EXPECT_DOUBLE_EQ(a.hip1_deg, b.hip1_deg);
  EXPECT_DOUBLE_EQ(a.hip2_deg, b.hip2_deg);
  EXPECT_DOUBLE_EQ(a.knee_deg, b.knee_deg);
}

GaitParams NonDefaultParams() {
  GaitParams p;
  p.stance_start = {11.5, 22.25, 33.0};
  p.stance_end = {-14.0, 18.5, 27.75};
  p.swing_mid = {1.0, 55.0, 65.0};
  p.stance_mid_hip1_deg = 3.5;
  p.tolerance_deg = 1.25;
  p.first_swing = TripodGroup::kB;
  return p;
}

TEST(JsonCodec, EmptyDocumentKeepsBase) {
  const GaitParams base = NonDefaultParams();
  const GaitParams p = api::GaitParamsFromJson(json::object(), base);
  ExpectPointEq(p.stance_start, base.stance_start);
  ExpectPointEq(p.stance_end, base.stance_end);
  ExpectPointEq(p.swing_mid, base.swing_mid);
  EXPECT_DOUBLE_EQ(p.stance_mid_hip1_deg, base.stance_mid_hip1_deg);
  EXPECT_DOUBLE_EQ(p.tolerance_deg, base.tolerance_deg);
  EXPECT_EQ(p.first_swing, TripodGroup::kB);
}

TEST(JsonCodec, PartialDocumentOverridesOnlyGivenKeys) {
  const GaitParams base = NonDefaultParams();
  const GaitParams p = api::GaitParamsFromJson(
      json{{"swing_mid", {{"hip1_deg", 5.0}, {"hip2_deg", 50.0}, {"knee_deg", 70.0}}},
           {"tolerance_deg", 3.0}},
      base);
  ExpectPointEq(p.swing_mid, GaitPoint{5.0, 50.0, 70.0});
  EXPECT_DOUBLE_EQ(p.tolerance_deg, 3.0);
  ExpectPointEq(p.stance_start, base.stance_start);
  ExpectPointEq(p.stance_end, base.stance_end);
  EXPECT_DOUBLE_EQ(p.stance_mid_hip1_deg, base.stance_mid_hip1_deg);
  EXPECT_EQ(p.first_swing, base.first_swing);
}

TEST(JsonCodec, PointsAsObjectsAndArrays) {
  const GaitParams p = api::GaitParamsFromJson(
      json{{"stance_start", {{"hip1_deg", 25.0}, {"hip2_deg", 15.0}, {"knee_deg", 10.0}}},
           {"stance_end", json::array({-25.0, 16.0, 12.0})},
           {"first_swing", "B"}});
  ExpectPointEq(p.stance_start, GaitPoint{25.0, 15.0, 10.0});
  ExpectPointEq(p.stance_end, GaitPoint{-25.0, 16.0, 12.0});
  EXPECT_EQ(p.first_swing, TripodGroup::kB);
}

TEST(JsonCodec, ParsedTextDocument) {
  const json doc = api::ParseJson(R"({"stance_mid_hip1_deg": -4.5, "first_swing": "A"})", "t");
  const GaitParams p = api::GaitParamsFromJson(doc, NonDefaultParams());
  EXPECT_DOUBLE_EQ(p.stance_mid_hip1_deg, -4.5);
  EXPECT_EQ(p.first_swing, TripodGroup::kA);
}

TEST(JsonCodec, UnknownKeysThrowWithPath) {
  ExpectCodecError(json{{"stance_strat", json::array({1.0, 2.0, 3.0})}}, "stance_strat");
  ExpectCodecError(
      json{{"swing_mid",
            {{"hip1_deg", 0.0}, {"hip2_deg", 60.0}, {"knee_deg", 60.0}, {"ankle_deg", 1.0}}}},
      "gait.swing_mid");
}

TEST(JsonCodec, WrongTypesThrowWithPath) {
  ExpectCodecError(json::array({1, 2, 3}), "gait");
  ExpectCodecError(json{{"tolerance_deg", "2"}}, "gait.tolerance_deg");
  ExpectCodecError(json{{"stance_mid_hip1_deg", true}}, "gait.stance_mid_hip1_deg");
  ExpectCodecError(json{{"stance_start", "20,20,20"}}, "gait.stance_start");
  ExpectCodecError(json{{"stance_start", json::array({1.0, 2.0})}}, "gait.stance_start");
  ExpectCodecError(json{{"stance_end", json::array({1.0, "x", 3.0})}}, "gait.stance_end[1]");
  ExpectCodecError(
      json{{"stance_start", {{"hip1_deg", 1.0}, {"hip2_deg", nullptr}, {"knee_deg", 3.0}}}},
      "gait.stance_start.hip2_deg");
  ExpectCodecError(json{{"swing_mid", {{"hip1_deg", 1.0}, {"hip2_deg", 2.0}}}}, "gait.swing_mid");
}

TEST(JsonCodec, NonFiniteNumbersThrowWithPath) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  ExpectCodecError(json{{"tolerance_deg", nan}}, "gait.tolerance_deg");
  ExpectCodecError(json{{"stance_mid_hip1_deg", inf}}, "gait.stance_mid_hip1_deg");
  ExpectCodecError(json{{"stance_start", json::array({0.0, -inf, 0.0})}}, "gait.stance_start[1]");
  ExpectCodecError(json{{"swing_mid", {{"hip1_deg", 0.0}, {"hip2_deg", 60.0}, {"knee_deg", nan}}}},
                   "gait.swing_mid.knee_deg");
}

TEST(JsonCodec, BadFirstSwingThrows) {
  ExpectCodecError(json{{"first_swing", "C"}}, "gait.first_swing");
  ExpectCodecError(json{{"first_swing", "a"}}, "gait.first_swing");
  ExpectCodecError(json{{"first_swing", 0}}, "gait.first_swing");
}

TEST(JsonCodec, OutOfRangeValuesThrowWithPath) {
  ExpectCodecError(json{{"tolerance_deg", 0.0}}, "gait.tolerance_deg");
  ExpectCodecError(json{{"tolerance_deg", -1.0}}, "gait.tolerance_deg");
  ExpectCodecError(json{{"tolerance_deg", 45.5}}, "gait.tolerance_deg");
  ExpectCodecError(json{{"stance_start", json::array({181.0, 20.0, 20.0})}}, "gait.stance_start");
  // The upper bound is inclusive.
  EXPECT_DOUBLE_EQ(api::GaitParamsFromJson(json{{"tolerance_deg", 45.0}}).tolerance_deg, 45.0);
}

TEST(JsonCodec, GaitParamsRoundTrip) {
  const GaitParams in = NonDefaultParams();
  const json doc = api::ToJson(in);
  EXPECT_EQ(doc.at("first_swing"), "B");
  // Round-trip over a different base, so nothing can come from the base.
  const GaitParams out = api::GaitParamsFromJson(api::ParseJson(doc.dump(), "doc"), GaitParams{});
  ExpectPointEq(out.stance_start, in.stance_start);
  ExpectPointEq(out.stance_end, in.stance_end);
  ExpectPointEq(out.swing_mid, in.swing_mid);
  EXPECT_DOUBLE_EQ(out.stance_mid_hip1_deg, in.stance_mid_hip1_deg);
  EXPECT_DOUBLE_EQ(out.tolerance_deg, in.tolerance_deg);
  EXPECT_EQ(out.first_swing, in.first_swing);
}

TEST(JsonCodec, MetricsHaveEveryContractKey) {
  GaitMetrics m;
  m.distance_m = 1.5;
  m.fell = true;
  m.time_to_stable_s = 4.25;
  for (int leg = 0; leg < kLegCount; ++leg) m.stance_load_n[leg] = 10.0 + leg;
  const json doc = api::ToJson(m);
  for (const char* key :
       {"duration_s", "distance_m", "speed_m_per_min", "lateral_drift_m_per_m",
        "heading_change_deg", "cycle_period_s", "cycle_period_cv", "touchdown_spread_s",
        "time_to_stable_s", "min_body_height_m", "mean_body_height_m", "body_height_std_m",
        "max_tilt_deg", "fell", "mean_abs_torque_nm", "energy_j_per_m", "stance_load_n"}) {
    EXPECT_TRUE(doc.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(doc.at("distance_m").get<double>(), 1.5);
  EXPECT_EQ(doc.at("fell"), true);
  EXPECT_DOUBLE_EQ(doc.at("time_to_stable_s").get<double>(), 4.25);
  const json& load = doc.at("stance_load_n");
  ASSERT_TRUE(load.is_array());
  ASSERT_EQ(load.size(), 6u);
  for (int leg = 0; leg < kLegCount; ++leg) EXPECT_DOUBLE_EQ(load[leg].get<double>(), 10.0 + leg);
}

TEST(JsonCodec, MetricsWithoutStableGaitGiveNull) {
  const json doc = api::ToJson(GaitMetrics{});
  ASSERT_TRUE(doc.contains("time_to_stable_s"));
  EXPECT_TRUE(doc.at("time_to_stable_s").is_null());
  EXPECT_EQ(doc.at("fell"), false);
}

TEST(JsonCodec, ParseJsonRejectsBadText) {
  for (const char* text : {"", "{", "{\"a\": }", "not json", "{\"a\": 1} trailing"}) {
    try {
      api::ParseJson(text, "gait.json");
      ADD_FAILURE() << "no CodecError for '" << text << "'";
    } catch (const api::CodecError& e) {
      EXPECT_NE(std::string(e.what()).find("gait.json"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(api::ParseJson("{\"a\": [1, 2]}", "x").at("a").size(), 2u);
}

}  // namespace
}  // namespace hexapod
