#include "sim/physics/terrain.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "sim/engine/simulation.hpp"

namespace hexapod {
namespace {

TerrainSpec Boxes(double height, std::uint32_t seed) {
  TerrainSpec s;
  s.kind = TerrainKind::kBoxes;
  s.height_m = height;
  s.seed = seed;
  return s;
}

TerrainSpec Field(double height, std::uint32_t seed) {
  TerrainSpec s;
  s.kind = TerrainKind::kHeightField;
  s.height_m = height;
  s.seed = seed;
  return s;
}

TerrainSpec Slope(double deg) {
  TerrainSpec s;
  s.kind = TerrainKind::kSlope;
  s.slope_deg = deg;
  return s;
}

// One step of a world built in `pose`, in zero gravity: does the body touch the environment?
bool BodyTouchesAfterOneStep(const InitialPose& pose, const TerrainSpec& terrain) {
  PhysicsConfig zero_g;
  zero_g.gravity_z = 0.0;
  HexapodWorld world(RobotSpec{}, zero_g, pose, terrain);
  world.Step();
  SensorFrame s;
  world.ReadSensors(s);
  return s.body_ground_contact;
}

bool SameBoxes(const std::vector<TerrainBox>& a, const std::vector<TerrainBox>& b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](const TerrainBox& p, const TerrainBox& q) {
           return p.x_m == q.x_m && p.y_m == q.y_m && p.size_m == q.size_m &&
                  p.yaw_rad == q.yaw_rad && p.height_m == q.height_m;
         });
}

TEST(Terrain, GenerationIsReproducibleBySeed) {
  EXPECT_TRUE(SameBoxes(GenerateBoxes(Boxes(0.03, 4)), GenerateBoxes(Boxes(0.03, 4))));
  EXPECT_FALSE(SameBoxes(GenerateBoxes(Boxes(0.03, 4)), GenerateBoxes(Boxes(0.03, 5))));
  EXPECT_EQ(GenerateHeightGrid(Field(0.03, 4)).z_m, GenerateHeightGrid(Field(0.03, 4)).z_m);
  EXPECT_NE(GenerateHeightGrid(Field(0.03, 4)).z_m, GenerateHeightGrid(Field(0.03, 5)).z_m);
  // Height only scales: the same seed puts the same boxes in the same places.
  const auto low = GenerateBoxes(Boxes(0.01, 4)), high = GenerateBoxes(Boxes(0.04, 4));
  ASSERT_EQ(low.size(), high.size());
  EXPECT_EQ(low[7].x_m, high[7].x_m);
  EXPECT_NEAR(high[7].height_m, 4.0 * low[7].height_m, 1e-12);
}

TEST(Terrain, BoxesCoverTheAreaAtTheirDensity) {
  const TerrainArea& a = kTerrainArea;
  EXPECT_LE(a.x_min, -4.0);
  EXPECT_GE(a.x_max, 4.0);
  EXPECT_LE(a.y_min, -2.0);
  EXPECT_GE(a.y_max, 20.0);
  const auto boxes = GenerateBoxes(Boxes(0.03, 1));
  const double area = (a.x_max - a.x_min) * (a.y_max - a.y_min);
  // 2 per m², less the few dropped in and near the start zone.
  EXPECT_GT(static_cast<double>(boxes.size()), 0.95 * 2.0 * area);
  EXPECT_LE(static_cast<double>(boxes.size()), 2.0 * area);
  double max_y = a.y_min, min_y = a.y_max;
  for (const auto& b : boxes) {
    max_y = std::max(max_y, b.y_m);
    min_y = std::min(min_y, b.y_m);
  }
  EXPECT_GT(max_y, 19.0);
  EXPECT_LT(min_y, -1.0);
}

TEST(Terrain, StartZoneIsClearAndFlat) {
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    for (const auto& b : GenerateBoxes(Boxes(0.05, seed))) {
      EXPECT_GE(b.DistanceTo(0.0, 0.0), kStartZoneRadiusM);
    }
    const TerrainGeometry field = GenerateTerrain(Field(0.05, seed));
    for (double x = -1.2; x <= 1.2; x += 0.01) {
      for (double y = -1.2; y <= 1.2; y += 0.01) {
        if (std::hypot(x, y) <= kStartZoneRadiusM) {
          ASSERT_EQ(field.HeightAt(x, y), 0.0) << x << ", " << y;
        }
      }
    }
  }
  for (double deg : {-30.0, 10.0, 30.0}) {
    const TerrainGeometry slope = GenerateTerrain(Slope(deg));
    for (double y = -2.0; y <= kStartZoneRadiusM; y += 0.01) {
      ASSERT_EQ(slope.HeightAt(0.3, y), 0.0) << deg << " at " << y;
    }
  }
  // The robot's standing feet are all inside the start zone.
  Simulation sim(Scenario{});
  for (const auto& foot : sim.sensors().foot_position) {
    EXPECT_LT(std::hypot(foot.x(), foot.y()), kStartZoneRadiusM - 0.05);
  }
}

TEST(Terrain, HeightsStayWithinBounds) {
  for (const auto& b : GenerateBoxes(Boxes(0.03, 2))) {
    EXPECT_GT(b.height_m, 0.0);
    EXPECT_LE(b.height_m, 0.03);
    EXPECT_EQ(b.size_m, 0.2);
  }
  const HeightGrid g = GenerateHeightGrid(Field(0.03, 2));
  ASSERT_GE(g.nx, 2);
  EXPECT_LE(g.x0_m, kTerrainArea.x_min);
  EXPECT_GE(g.x0_m + g.Width(), kTerrainArea.x_max);
  EXPECT_GE(g.y0_m + g.Depth(), kTerrainArea.y_max);
  const auto [lo, hi] = std::minmax_element(g.z_m.begin(), g.z_m.end());
  EXPECT_GE(*lo, 0.0);
  EXPECT_LE(*hi, 0.03);
  EXPECT_GT(*hi, 0.02);  // the field does reach toward its height
  // Smooth enough to walk on: no step between neighbouring samples steeper than ~20°.
  for (int iy = 0; iy + 1 < g.ny; ++iy) {
    for (int ix = 0; ix + 1 < g.nx; ++ix) {
      const double z = g.z_m[iy * g.nx + ix];
      ASSERT_LT(std::abs(g.z_m[iy * g.nx + ix + 1] - z) / g.dx_m, 0.36);
      ASSERT_LT(std::abs(g.z_m[(iy + 1) * g.nx + ix] - z) / g.dy_m, 0.36);
    }
  }
  // A slope climbs at its angle once past the ramp.
  const TerrainGeometry slope = GenerateTerrain(Slope(10.0));
  const double rise = slope.HeightAt(0.0, 15.0) - slope.HeightAt(0.0, 5.0);
  EXPECT_NEAR(rise / 10.0, std::tan(10.0 * std::numbers::pi / 180.0), 1e-9);
  EXPECT_LT(GenerateTerrain(Slope(-10.0)).HeightAt(0.0, 10.0), -1.0);
}

TEST(Terrain, ValidateRejectsBadParameters) {
  EXPECT_THROW(Boxes(-0.01, 1).Validate(), std::invalid_argument);
  EXPECT_THROW(Boxes(0.0, 1).Validate(), std::invalid_argument);
  EXPECT_THROW(Field(2.0, 1).Validate(), std::invalid_argument);
  EXPECT_THROW(Slope(31.0).Validate(), std::invalid_argument);
  EXPECT_THROW(Slope(-31.0).Validate(), std::invalid_argument);
  EXPECT_NO_THROW(Slope(-30.0).Validate());
  TerrainSpec s = Boxes(0.03, 1);
  s.density_per_m2 = 0.0;
  EXPECT_THROW(s.Validate(), std::invalid_argument);
  Scenario scenario;
  scenario.terrain = Slope(45.0);
  EXPECT_THROW(scenario.Validate(), std::invalid_argument);
}

// Walks over the terrain and checks that feet in steady contact rest on the surface under
// them: the centre of the rounded tip sits one radius above TerrainGeometry::HeightAt. This
// checks the heightfield's orientation (Y-up in ODE) and the boxes' placement against the pure
// geometry. Touchdowns sink a few mm (the contact ERP takes that out at 20 % a step), so only
// feet loaded for 10 steps in a row count.
void ExpectFeetOnTheSurface(const TerrainSpec& terrain, double seconds, int min_raised) {
  Scenario scenario;
  scenario.terrain = terrain;
  const TerrainGeometry geometry = GenerateTerrain(terrain);
  Simulation sim(scenario);
  const RobotSpec& robot = scenario.robot;
  const double r = robot.tibia_radius_m;
  std::array<int, kLegCount> loaded_steps{};
  std::vector<double> gaps;  // on raised ground only
  int checked = 0;
  while (sim.time_s() < seconds) {
    ASSERT_TRUE(sim.Step()) << sim.divergence()->reason;
    const SensorFrame& s = sim.sensors();
    for (int leg = 0; leg < kLegCount; ++leg) {
      loaded_steps[leg] = s.foot_force[leg].z() > 5.0 ? loaded_steps[leg] + 1 : 0;
      if (loaded_steps[leg] < 10) continue;
      const int j = leg * kJointsPerLeg;
      const LegKinematics k = robot.Leg(leg, {s.angle[j], s.angle[j + 1], s.angle[j + 2]});
      const Eigen::Vector3d axis = s.body_orientation * (k.foot - k.knee).normalized();
      const Eigen::Vector3d centre = s.foot_position[leg] - r * axis;
      // A foot on a box edge rests on the corner, not the top: skip those.
      bool near_edge = false;
      for (const auto& b : geometry.boxes) {
        near_edge = near_edge || (b.Covers(centre.x(), centre.y(), -r - 0.01) &&
                                  !b.Covers(centre.x(), centre.y(), r + 0.01));
      }
      if (near_edge) continue;
      const double ground = geometry.HeightAt(centre.x(), centre.y());
      const double gap = centre.z() - r - ground;
      ++checked;
      EXPECT_NEAR(gap, 0.0, 0.01) << "leg " << leg << " at t " << sim.time_s() << " over ("
                                  << centre.x() << ", " << centre.y() << ") ground " << ground;
      if (ground > 0.005) gaps.push_back(std::abs(gap));
    }
  }
  EXPECT_GT(checked, 1000);
  ASSERT_GE(static_cast<int>(gaps.size()), min_raised)
      << "too few loaded feet on raised ground to test anything";
  std::sort(gaps.begin(), gaps.end());
  const double median = gaps[gaps.size() / 2], p95 = gaps[gaps.size() * 95 / 100];
  EXPECT_LT(median, 0.001);
  EXPECT_LT(p95, 0.003);
  std::printf("%s: %d feet checked, %zu on raised ground: median gap %.2f mm, 95%% %.2f mm\n",
              std::string(TerrainKindName(terrain.kind)).c_str(), checked, gaps.size(),
              median * 1e3, p95 * 1e3);
}

TEST(Terrain, FeetRestOnTopOfBoxes) {
  TerrainSpec dense = Boxes(0.03, 4);  // dense, wide boxes: more feet land flat on a top
  dense.density_per_m2 = 8.0;
  dense.box_size_m = 0.3;
  ExpectFeetOnTheSurface(dense, 15.0, 100);
}
TEST(Terrain, FeetRestOnTheHeightField) { ExpectFeetOnTheSurface(Field(0.03, 4), 15.0, 1000); }
TEST(Terrain, FeetRestOnTheSlope) { ExpectFeetOnTheSurface(Slope(8.0), 15.0, 500); }

// The body disc touching a box is a fall, like touching the ground plane.
TEST(Terrain, BodyOnABoxIsAFall) {
  const TerrainSpec terrain = Boxes(0.05, 3);
  const auto boxes = GenerateBoxes(terrain);
  const auto box = std::find_if(boxes.begin(), boxes.end(),
                                [](const TerrainBox& b) { return b.height_m > 0.02; });
  ASSERT_NE(box, boxes.end());
  // The body just sinks 1 mm into the box top; its lowest point stays clear of the plane and
  // the legs (reference pose, tibias hanging) reach no lower than the body's centre minus 0.25 m.
  InitialPose pose;
  pose.rest_on_ground = false;
  const double thickness = RobotSpec{}.body_thickness_m;
  pose.body_position = {box->x_m, box->y_m, box->height_m + 0.5 * thickness - 0.001};
  pose.legs.fill(LegAngles{0.0, 1.2, -1.2});  // femurs raised, tibias level: feet in the air
  EXPECT_TRUE(BodyTouchesAfterOneStep(pose, terrain));
  // The same pose over flat ground: the body is 1 box height above the plane, no contact.
  EXPECT_FALSE(BodyTouchesAfterOneStep(pose, TerrainSpec{}));
}

TEST(Terrain, BodyOnTheHeightFieldIsAFall) {
  const TerrainSpec terrain = Field(0.05, 3);
  const TerrainGeometry g = GenerateTerrain(terrain);
  InitialPose pose;
  pose.rest_on_ground = false;
  pose.legs.fill(LegAngles{0.0, 1.2, -1.2});
  const double x = 0.0, y = 6.0;
  // Lowest surface point under the disc (radius 0.5): put the body's bottom 1 mm below the
  // highest point under its centre region so it surely touches.
  double top = 0.0;
  for (double dx = -0.1; dx <= 0.1; dx += 0.02) {
    for (double dy = -0.1; dy <= 0.1; dy += 0.02) top = std::max(top, g.HeightAt(x + dx, y + dy));
  }
  ASSERT_GT(top, 0.005);
  pose.body_position = {x, y, top + 0.5 * RobotSpec{}.body_thickness_m - 0.001};
  EXPECT_TRUE(BodyTouchesAfterOneStep(pose, terrain));
}

// Terrain generation is part of building a world: the world keeps what it built.
TEST(Terrain, WorldKeepsItsGeometry) {
  HexapodWorld world(RobotSpec{}, PhysicsConfig{}, InitialPose{}, Boxes(0.03, 4));
  EXPECT_TRUE(SameBoxes(world.terrain().boxes, GenerateBoxes(Boxes(0.03, 4))));
  EXPECT_THROW(HexapodWorld(RobotSpec{}, PhysicsConfig{}, InitialPose{}, Slope(40.0)),
               std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
