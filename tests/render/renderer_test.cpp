// Real OSMesa frames (headless llvmpipe): the expected colours at pixels where the camera math
// says the ground, the body, an LCNN-coloured segment, a lit foot, the trail, a force arrow,
// terrain and the ghost are.

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

#include "sim/control/lcnn_controller.hpp"
#include "sim/render/osmesa_renderer.hpp"
#include "tests/render/render_test_util.hpp"

namespace hexapod::render {
namespace {

using Eigen::Vector3d;
using testing::LooksLike;

class OsMesaRendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { PreferSingleThreadedRasteriser(); }

  // The robot standing after 0.3 s, leg 1's femur (joint leg1.hip2) swapped to an LCNN.
  static Scene StandingScene(const Scenario& scenario = Scenario{}) {
    Simulation sim(scenario);
    while (sim.time_s() < 0.3) EXPECT_TRUE(sim.Step());
    LcnnModel m;
    m.net = Lcnn(LcnnShape{6, 2, 6.0});
    m.scaling.in_offset = Eigen::VectorXd::Zero(6);
    m.scaling.in_scale = Eigen::VectorXd::Ones(6);
    sim.controllers().RequestSwap(kLcnnJoint, std::make_unique<LcnnController>(m));
    EXPECT_TRUE(sim.Step());
    return ExtractScene(sim, {}, nullptr, ShareTerrain(sim));
  }

  // The pixel where a world point lands.
  static Rgba PixelAt(const ImageView& image, const CameraView& view, const Vector3d& world) {
    const auto p = ProjectToPixel(view, {image.width, image.height}, world);
    EXPECT_TRUE(p.has_value());
    const int x = static_cast<int>(p->x()), y = static_cast<int>(p->y());
    EXPECT_TRUE(x >= 0 && x < image.width && y >= 0 && y < image.height) << x << ", " << y;
    return image.At(std::clamp(x, 0, image.width - 1), std::clamp(y, 0, image.height - 1));
  }

  static Vector3d BodyTop(const Scene& s) {
    return s.robot.body.pose.position +
           s.robot.body.pose.orientation * Vector3d(0, 0, 0.5 * s.robot.body.shape.length_m);
  }

  static constexpr int kLcnnJoint = JointIndex(1, JointKind::kHip2);
  const FrameSize size_{640, 480};
  const Camera top_ = ParseCamera("top");
  OsMesaRenderer renderer_;
};

TEST_F(OsMesaRendererTest, KnownPoseHasTheExpectedColoursAtKnownPixels) {
  const Scene scene = StandingScene();
  const ImageView image = renderer_.Render(scene, top_, size_);
  ASSERT_EQ(image.width, 640);
  ASSERT_EQ(image.height, 480);
  ASSERT_EQ(image.bytes(), 640u * 480u * 4u);
  const CameraView view = ViewOf(top_, scene.robot.body.pose);

  // Ground: 0.5 m checker squares, dark where the square indices add up odd, in view and well
  // away from the robot and its shadow (which falls toward +X, +Y).
  EXPECT_TRUE(LooksLike(PixelAt(image, view, {-1.75, -1.25, 0.0}), kGroundDarkColour, 3));
  EXPECT_TRUE(LooksLike(PixelAt(image, view, {1.75, -1.25, 0.0}), kGroundLightColour, 3));
  EXPECT_TRUE(LooksLike(PixelAt(image, view, {-1.25, 0.75, 0.0}), kGroundLightColour, 3));
  // The body's top face, lit from above.
  EXPECT_TRUE(LooksLike(PixelAt(image, view, BodyTop(scene)), kBodyColour));
  EXPECT_TRUE(
      LooksLike(PixelAt(image, view, BodyTop(scene) + Vector3d(0.3, 0.2, 0.0)), kBodyColour));
  // Segments in their joint's controller colour: the swapped femur orange, the others blue.
  const auto centre = [&](int joint) { return scene.robot.segments[joint].pose.position; };
  EXPECT_TRUE(LooksLike(PixelAt(image, view, centre(kLcnnJoint)), kLcnnColour));
  EXPECT_TRUE(LooksLike(PixelAt(image, view, centre(JointIndex(0, JointKind::kHip2))), kPidColour));
  EXPECT_TRUE(LooksLike(PixelAt(image, view, centre(JointIndex(1, JointKind::kHip1))), kPidColour));
  EXPECT_TRUE(LooksLike(PixelAt(image, view, centre(JointIndex(4, JointKind::kHip2))), kPidColour));
}

TEST_F(OsMesaRendererTest, FeetLightUpOnContact) {
  Scene scene = StandingScene();
  ASSERT_TRUE(scene.feet[2].contact);
  // A point on foot 2's ball, 45° up on the side away from the knee (the tibia covers its top).
  const Solid& tibia = scene.robot.segments[JointIndex(2, JointKind::kKnee)];
  const Vector3d axis = tibia.pose.orientation * Vector3d::UnitZ();  // knee → foot
  const Vector3d ball =
      tibia.pose.position + (0.5 * tibia.shape.length_m - tibia.shape.radius_m) * axis;
  Vector3d out(axis.x(), axis.y(), 0.0);
  const Vector3d side = (out.normalized() + Vector3d::UnitZ()).normalized();
  const Vector3d on_ball = ball + 0.9 * 1.6 * tibia.shape.radius_m * side;
  const CameraView view = ViewOf(top_, scene.robot.body.pose);
  EXPECT_TRUE(LooksLike(PixelAt(renderer_.Render(scene, top_, size_), view, on_ball),
                        kFootContactColour, 20));
  scene.feet[2].contact = false;
  EXPECT_TRUE(
      LooksLike(PixelAt(renderer_.Render(scene, top_, size_), view, on_ball), kFootColour, 20));
}

TEST_F(OsMesaRendererTest, DrawsTheTrailOnTheGround) {
  Scene scene = StandingScene();
  for (double x = -1.9; x < -0.95; x += 0.05) scene.trail.push_back({x, -1.25, 0.15});
  const CameraView view = ViewOf(top_, scene.robot.body.pose);
  const ImageView image = renderer_.Render(scene, top_, size_);
  EXPECT_TRUE(LooksLike(PixelAt(image, view, {-1.5, -1.25, 0.012}), kTrailColour, 3));
  EXPECT_TRUE(LooksLike(PixelAt(image, view, {-1.5, -1.35, 0.0}), kGroundLightColour, 3))
      << "the trail is a thin line";
}

TEST_F(OsMesaRendererTest, TheShadowDarkensTheGroundOnceBesideTheRobot) {
  const Scene scene = StandingScene();
  const CameraView view = ViewOf(top_, scene.robot.body.pose);
  const ImageView image = renderer_.Render(scene, top_, size_);
  // The ground colours under one and under two layers of the shadow (black at alpha 0.35).
  const auto is = [](Rgba got, Rgb ground, double k) {
    return std::abs(got.r - k * ground.r) <= 3 && std::abs(got.g - k * ground.g) <= 3 &&
           std::abs(got.b - k * ground.b) <= 3;
  };
  int once = 0, twice = 0;
  const Vector3d c = scene.robot.body.pose.position;
  for (double x = -0.6; x <= 0.6; x += 0.01) {
    for (double y = -0.6; y <= 0.6; y += 0.01) {
      const Rgba p = PixelAt(image, view, {c.x() + x, c.y() + y, 0.0});
      for (const Rgb ground : {kGroundLightColour, kGroundDarkColour}) {
        once += is(p, ground, 0.65) ? 1 : 0;
        twice += is(p, ground, 0.65 * 0.65) ? 1 : 0;
      }
    }
  }
  // Beside the body and under the legs (the light falls from −X, −Y), overlapping parts
  // darkening a pixel once only.
  EXPECT_GT(once, 200) << once;
  EXPECT_EQ(twice, 0);
}

TEST_F(OsMesaRendererTest, ForceArrowsAreScaledToTheForce) {
  Scene scene = StandingScene();
  // Foot 3 is on the camera's side; a 100 N push draws a 0.6 m arrow, 50 N one of 0.3 m.
  const Camera side = ParseCamera("orbit:az=-90,el=8,dist=3");
  const CameraView view = ViewOf(side, scene.robot.body.pose);
  const Vector3d foot = scene.feet[3].position_m;
  scene.feet[3].force_n = {0.0, 0.0, 100.0};
  const ImageView long_arrow = renderer_.Render(scene, side, size_);
  EXPECT_TRUE(LooksLike(PixelAt(long_arrow, view, foot + Vector3d(0, 0, 0.45)), kForceColour, 25));
  EXPECT_FALSE(LooksLike(PixelAt(long_arrow, view, foot + Vector3d(0, 0, 0.75)), kForceColour, 25));
  scene.feet[3].force_n = {0.0, 0.0, 50.0};
  const ImageView short_arrow = renderer_.Render(scene, side, size_);
  EXPECT_TRUE(LooksLike(PixelAt(short_arrow, view, foot + Vector3d(0, 0, 0.2)), kForceColour, 25));
  EXPECT_FALSE(
      LooksLike(PixelAt(short_arrow, view, foot + Vector3d(0, 0, 0.45)), kForceColour, 25));
}

TEST_F(OsMesaRendererTest, GhostShowsTheTargetPose) {
  Scene scene = StandingScene();
  std::array<double, kJointCount> lifted{};
  for (int leg = 0; leg < kLegCount; ++leg) lifted[leg * 3 + 1] = DegToRad(70.0);  // femurs up
  scene.ghost = PoseFromJointAngles(Scenario{}.robot, scene.robot.body.pose, lifted);
  const Camera side = ParseCamera("orbit:az=-90,el=8,dist=3");
  const CameraView view = ViewOf(side, scene.robot.body.pose);
  // The ghost's leg-3 knee, high above where the real knee is.
  const Solid& femur = scene.ghost->segments[JointIndex(3, JointKind::kHip2)];
  const Vector3d ghost_point = femur.pose.position;
  const Rgba with = PixelAt(renderer_.Render(scene, side, size_), view, ghost_point);
  scene.ghost.reset();
  const Rgba without = PixelAt(renderer_.Render(scene, side, size_), view, ghost_point);
  // Translucent cyan over whatever is behind: bluer than without it, but not the ghost colour.
  const auto blueness = [](Rgba c) { return int(c.b) - int(c.r); };
  EXPECT_GT(blueness(with), blueness(without) + 30) << "ghost missing";
  EXPECT_FALSE(LooksLike(with, kGhostColour, 10)) << "the ghost must be translucent";
}

TEST_F(OsMesaRendererTest, DrawsTerrainBoxesAndHeightFields) {
  Scenario boxes;
  boxes.terrain.kind = TerrainKind::kBoxes;
  boxes.terrain.height_m = 0.05;
  const Scene box_scene = StandingScene(boxes);
  const Camera high = ParseCamera("top:dist=8");
  const CameraView view = ViewOf(high, box_scene.robot.body.pose);
  const ImageView image = renderer_.Render(box_scene, high, size_);
  int checked = 0;
  for (const TerrainBox& b : box_scene.terrain->boxes) {
    const auto p = ProjectToPixel(view, size_, {b.x_m, b.y_m, b.height_m});
    // In view, clear of the robot, and not under a neighbour (boxes may overlap).
    if (!p || p->x() < 5 || p->x() > 635 || p->y() < 5 || p->y() > 475) continue;
    if (std::hypot(b.x_m, b.y_m) < 1.6) continue;
    bool covered = false;
    for (const TerrainBox& o : box_scene.terrain->boxes) {
      covered = covered || (&o != &b && o.height_m > b.height_m && o.Covers(b.x_m, b.y_m, -0.01));
    }
    if (covered) continue;
    EXPECT_TRUE(LooksLike(PixelAt(image, view, {b.x_m, b.y_m, b.height_m}), kTerrainColour, 6))
        << "box at " << b.x_m << ", " << b.y_m;
    ++checked;
  }
  EXPECT_GT(checked, 3);

  Scenario field;
  field.terrain.kind = TerrainKind::kHeightField;
  field.terrain.height_m = 0.05;
  const Scene field_scene = StandingScene(field);
  const ImageView field_image = renderer_.Render(field_scene, high, size_);
  // Squares of the height field, away from the robot: (2.75, 2.25) is in an odd square.
  for (const auto& [x, y, colour] :
       {std::tuple{2.75, 2.25, kFieldDarkColour}, std::tuple{-2.25, 2.75, kFieldLightColour},
        std::tuple{2.25, -1.75, kFieldLightColour}}) {
    const Vector3d p(x, y, field_scene.terrain->HeightAt(x, y));
    EXPECT_TRUE(LooksLike(PixelAt(field_image, view, p), colour, 10)) << x << ", " << y;
  }
}

TEST_F(OsMesaRendererTest, OneRendererDrawsScenesOfDifferentTerrainsInTurn) {
  // A render thread serving several sessions: each frame shows its own scene's ground.
  Scenario field, slope;
  field.terrain.kind = TerrainKind::kHeightField;
  slope.terrain.kind = TerrainKind::kSlope;
  slope.terrain.slope_deg = 10.0;
  const Scene scenes[] = {StandingScene(field), StandingScene(), StandingScene(slope)};
  const Camera high = ParseCamera("top:dist=8");
  const Vector3d point(2.75, 2.25, 0.0);  // an odd square
  for (int round = 0; round < 2; ++round) {
    for (const Scene& scene : scenes) {
      const CameraView view = ViewOf(high, scene.robot.body.pose);
      const Vector3d p(point.x(), point.y(),
                       scene.terrain ? scene.terrain->HeightAt(point.x(), point.y()) : 0.0);
      const Rgb want = scene.terrain ? kFieldDarkColour : kGroundDarkColour;
      EXPECT_TRUE(LooksLike(PixelAt(renderer_.Render(scene, high, size_), view, p), want, 12))
          << "round " << round << (scene.terrain ? " terrain" : " flat");
    }
  }
}

TEST_F(OsMesaRendererTest, RefusesBadSizesAndKeepsWorkingAtAnyValidSize) {
  const Scene scene = StandingScene();
  EXPECT_THROW(renderer_.Render(scene, top_, {1281, 720}), std::invalid_argument);
  EXPECT_THROW(renderer_.Render(scene, top_, {640, 721}), std::invalid_argument);
  EXPECT_THROW(renderer_.Render(scene, top_, {0, 0}), std::invalid_argument);
  for (const FrameSize size :
       {FrameSize{320, 240}, FrameSize{1280, 720}, FrameSize{16, 16}, FrameSize{640, 480}}) {
    const ImageView image = renderer_.Render(scene, top_, size);
    EXPECT_EQ(image.width, size.width);
    EXPECT_EQ(image.height, size.height);
    const CameraView view = ViewOf(top_, scene.robot.body.pose);
    EXPECT_TRUE(LooksLike(PixelAt(image, view, BodyTop(scene)), kBodyColour))
        << FormatFrameSize(size);
  }
}

TEST_F(OsMesaRendererTest, EveryCameraModeSeesTheRobot) {
  const Scene scene = StandingScene();
  for (const char* text :
       {"follow", "orbit:az=120,el=40,dist=4", "fixed:x=2,y=-3,z=1.5,tx=0,ty=0", "top"}) {
    const Camera camera = ParseCamera(text);
    const ImageView image = renderer_.Render(scene, camera, size_);
    EXPECT_TRUE(LooksLike(PixelAt(image, ViewOf(camera, scene.robot.body.pose), BodyTop(scene)),
                          kBodyColour, 16))
        << text;
  }
}

// Over flat ground a frame usually keeps the last frame's depths (its robot's lie in front of
// them all), and its shadow darkens the pixels its alpha marks. What it shows must not depend on
// what was drawn before: pixel for pixel the picture of a fresh renderer, for cameras from low
// to high and wide, after frames of other scenes, cameras and terrain, and on through more than
// a whole cycle of depth slices.
TEST_F(OsMesaRendererTest, AFrameShowsTheSameWhateverWasDrawnBefore) {
  const Scene scene = StandingScene();
  Scenario boxes;
  boxes.terrain.kind = TerrainKind::kBoxes;
  const Scene others[] = {StandingScene(boxes), StandingScene()};
  const FrameSize size{320, 240};
  const auto rgb = [](const ImageView& image) {
    std::vector<Rgb> out;
    for (int y = 0; y < image.height; ++y) {
      for (int x = 0; x < image.width; ++x) {
        const Rgba p = image.At(x, y);
        out.push_back({p.r, p.g, p.b});
      }
    }
    return out;
  };
  // "" if the same, else how many pixels differ and the first of them.
  const auto differences = [&](const std::vector<Rgb>& got, const std::vector<Rgb>& want) {
    std::size_t count = 0, first = 0;
    for (std::size_t i = got.size(); i-- > 0;) {
      if (got[i].r != want[i].r || got[i].g != want[i].g || got[i].b != want[i].b) {
        ++count;
        first = i;
      }
    }
    if (count == 0) return std::string();
    const auto width = static_cast<std::size_t>(size.width);
    return std::to_string(count) + " pixels differ, the first at (" +
           std::to_string(first % width) + ", " + std::to_string(first / width) +
           "): " + HexOf(got[first]) + " instead of " + HexOf(want[first]);
  };
  const char* cameras[] = {"follow",
                           "follow:el=-2",
                           "orbit:az=30,el=60,dist=20",
                           "orbit:az=10,el=5,dist=50,fov=120",
                           "top:dist=50,fov=120",
                           "top",
                           "fixed:x=3,y=-4,z=0.4,tx=0,ty=0,tz=0.1"};
  for (const char* text : cameras) {
    const Camera camera = ParseCamera(text);
    const auto first = rgb(OsMesaRenderer().Render(scene, camera, size));
    for (const Scene& other : others) {
      for (const char* other_camera : {"orbit:az=150,el=10,dist=1.5", "top:dist=1"}) {
        renderer_.Render(other, ParseCamera(other_camera), size);
      }
    }
    EXPECT_EQ(differences(rgb(renderer_.Render(scene, camera, size)), first), "") << text;
  }

  // 300 frames of the default camera (more than one cycle of depth slices): 2 clear the depths.
  const Camera follow = ParseCamera("follow");
  const auto first = rgb(OsMesaRenderer().Render(scene, follow, size));
  const std::uint64_t depth_clears = renderer_.depth_clears();
  for (int frame = 0; frame < 300; ++frame) {
    const auto image = rgb(renderer_.Render(scene, follow, size));
    if (frame % 25 == 0 || frame >= 250) ASSERT_EQ(differences(image, first), "") << frame;
  }
  EXPECT_EQ(renderer_.depth_clears() - depth_clears, 2);
}

TEST(OsMesaRendererThreads, OneRendererPerThreadRendersAtTheSameTime) {
  PreferSingleThreadedRasteriser();
  Simulation sim{Scenario{}};
  const Scene scene = ExtractScene(sim);  // a copy for each thread to draw
  const Camera top = ParseCamera("top");
  const CameraView view = ViewOf(top, scene.robot.body.pose);
  const Vector3d body_top = scene.robot.body.pose.position + Vector3d(0, 0, 0.025);
  std::atomic<int> good{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 2; ++t) {
    threads.emplace_back([&, t] {
      OsMesaRenderer renderer;  // made, used and destroyed on this thread
      const FrameSize size = t == 0 ? FrameSize{320, 240} : FrameSize{640, 480};
      for (int k = 0; k < 5; ++k) {
        const ImageView image = renderer.Render(scene, top, size);
        const auto p = ProjectToPixel(view, size, body_top);
        if (p &&
            LooksLike(image.At(static_cast<int>(p->x()), static_cast<int>(p->y())), kBodyColour)) {
          ++good;
        }
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(good.load(), 10);
}

}  // namespace
}  // namespace hexapod::render
