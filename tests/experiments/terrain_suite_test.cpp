#include "sim/experiments/terrain_suite.hpp"

#include <gtest/gtest.h>

#include "api/json_codec.hpp"

namespace hexapod {
namespace {

TerrainSuiteSpec SmallSuite() {
  TerrainSuiteSpec spec;
  spec.heights_m = {0.0, 0.04};
  spec.seeds = 2;
  spec.seconds = 4.0;
  return spec;
}

bool SameWalk(const TerrainWalk& a, const TerrainWalk& b) {
  return a.height_m == b.height_m && a.seed == b.seed && a.terrain == b.terrain &&
         a.distance_m == b.distance_m && a.speed_m_per_min == b.speed_m_per_min &&
         a.heading_change_deg == b.heading_change_deg && a.fell == b.fell && a.passed == b.passed &&
         a.metrics.min_body_height_m == b.metrics.min_body_height_m &&
         a.divergence.has_value() == b.divergence.has_value();
}

TEST(TerrainSuite, ProducesTheResultFields) {
  const TerrainSuiteSpec spec = SmallSuite();
  std::size_t last_done = 0, last_total = 0;
  const TerrainSuiteResult r = RunTerrainSuite(spec, 2, [&](std::size_t done, std::size_t total) {
    last_done = done;
    last_total = total;
  });
  ASSERT_TRUE(r.completed);
  EXPECT_EQ(last_total, 3u);  // the flat reference and one height × 2 seeds
  EXPECT_EQ(last_done, 3u);

  EXPECT_EQ(r.flat.terrain.kind, TerrainKind::kFlat);
  EXPECT_GT(r.flat.distance_m, 0.1);
  EXPECT_FALSE(r.flat.fell);
  EXPECT_TRUE(r.flat.passed);
  EXPECT_DOUBLE_EQ(r.pass_distance_m, 0.5 * r.flat.distance_m);
  EXPECT_NEAR(r.flat.speed_m_per_min, 60.0 * r.flat.distance_m / 4.0, 1e-9);

  ASSERT_EQ(r.heights.size(), 2u);
  ASSERT_EQ(r.walks.size(), 4u);
  for (std::size_t h = 0; h < 2; ++h) {
    const TerrainHeightSummary& s = r.heights[h];
    EXPECT_EQ(s.height_m, spec.heights_m[h]);
    EXPECT_EQ(s.walks, 2);
    EXPECT_DOUBLE_EQ(s.pass_rate, s.passed / 2.0);
    const TerrainWalk& a = r.walks[2 * h];
    const TerrainWalk& b = r.walks[2 * h + 1];
    EXPECT_EQ(a.seed, 1u);
    EXPECT_EQ(b.seed, 2u);
    EXPECT_DOUBLE_EQ(s.median_speed_m_per_min, 0.5 * (a.speed_m_per_min + b.speed_m_per_min));
    EXPECT_EQ(s.passed, int{a.passed} + int{b.passed});
    EXPECT_EQ(s.falls, int{a.fell} + int{b.fell});
    for (const TerrainWalk* w : {&a, &b}) {
      EXPECT_EQ(w->height_m, spec.heights_m[h]);
      EXPECT_EQ(w->passed, !w->fell && !w->divergence && w->distance_m >= r.pass_distance_m);
    }
  }
  // Height 0 is the flat reference itself; a raised height is real terrain, seed by seed.
  EXPECT_EQ(r.walks[0].distance_m, r.flat.distance_m);
  EXPECT_EQ(r.walks[1].distance_m, r.flat.distance_m);
  EXPECT_EQ(r.walks[2].terrain.kind, TerrainKind::kBoxes);
  EXPECT_EQ(r.walks[2].terrain.height_m, 0.04);
  EXPECT_EQ(r.walks[3].terrain.seed, 2u);
  EXPECT_NE(r.walks[2].distance_m, r.walks[3].distance_m);

  const nlohmann::json j = api::TerrainSuiteToJson(spec, r);
  for (const char* key : {"kind", "terrain", "heights_m", "seeds", "seconds", "pass_fraction",
                          "flat", "flat_distance_m", "pass_distance_m", "summary", "walks"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["summary"].size(), 2u);
  EXPECT_EQ(j["walks"].size(), 4u);
  EXPECT_TRUE(j["summary"][1].contains("median_speed_m_per_min"));
  EXPECT_TRUE(j["walks"][3].contains("passed"));
}

TEST(TerrainSuite, SameResultForAnyWorkerCount) {
  TerrainSuiteSpec spec = SmallSuite();
  spec.heights_m = {0.02, 0.04};
  spec.seconds = 3.0;
  const TerrainSuiteResult one = RunTerrainSuite(spec, 1);
  const TerrainSuiteResult two = RunTerrainSuite(spec, 2);
  ASSERT_EQ(one.walks.size(), two.walks.size());
  EXPECT_TRUE(SameWalk(one.flat, two.flat));
  for (std::size_t i = 0; i < one.walks.size(); ++i) {
    EXPECT_TRUE(SameWalk(one.walks[i], two.walks[i])) << "walk " << i;
  }
  EXPECT_EQ(api::TerrainSuiteToJson(spec, one).dump(), api::TerrainSuiteToJson(spec, two).dump());
}

TEST(TerrainSuite, RejectsBadSpecs) {
  TerrainSuiteSpec spec = SmallSuite();
  spec.heights_m = {};
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
  spec.heights_m = {0.01, -0.01};
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
  spec.heights_m = {0.01};
  spec.seeds = 0;
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
  spec.seeds = 2;
  spec.terrain.kind = TerrainKind::kSlope;
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
  spec.terrain.kind = TerrainKind::kBoxes;
  spec.base.physics.solver = Solver::kQuick;
  EXPECT_THROW(spec.Validate(), std::invalid_argument);
  spec.base.physics.solver = Solver::kStep;
  EXPECT_NO_THROW(spec.Validate());
}

}  // namespace
}  // namespace hexapod
