// Frame sizes, camera texts and the camera math the renderer and the tests share.

#include "sim/render/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace hexapod::render {
namespace {

using Eigen::Vector3d;

TEST(RenderFrameSize, ParsesAndRefusesSizesOutOfRange) {
  EXPECT_EQ(ParseFrameSize("640x480"), (FrameSize{640, 480}));
  EXPECT_EQ(ParseFrameSize("1280x720"), (FrameSize{1280, 720}));
  EXPECT_EQ(ParseFrameSize("16x16"), (FrameSize{16, 16}));
  for (const char* bad : {"1281x720", "1280x721", "15x480", "640x0", "0x0", "-640x480"}) {
    try {
      ParseFrameSize(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("1280"), std::string::npos) << e.what();
    }
  }
  for (const char* bad : {"640", "640x", "x480", "640x480x3", "axb", "640 x 480", ""}) {
    EXPECT_THROW(ParseFrameSize(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(ValidateFrameSize({2000, 100}), std::invalid_argument);
  EXPECT_EQ(FormatFrameSize({320, 240}), "320x240");
}

TEST(RenderCamera, ParsesEveryModeWithItsKeys) {
  EXPECT_EQ(ParseCamera("follow").mode, CameraMode::kFollow);
  const Camera orbit = ParseCamera("orbit:az=30,el=15,dist=4.5");
  EXPECT_EQ(orbit.mode, CameraMode::kOrbit);
  EXPECT_DOUBLE_EQ(orbit.azimuth_deg, 30.0);
  EXPECT_DOUBLE_EQ(orbit.elevation_deg, 15.0);
  EXPECT_DOUBLE_EQ(orbit.distance_m, 4.5);
  const Camera fixed = ParseCamera("fixed:x=1,y=-2,z=3,tz=0.5");
  EXPECT_EQ(fixed.mode, CameraMode::kFixed);
  EXPECT_EQ(fixed.eye, Vector3d(1, -2, 3));
  EXPECT_DOUBLE_EQ(fixed.target.z(), 0.5);
  const Camera top = ParseCamera("top");
  EXPECT_EQ(top.mode, CameraMode::kTop);
  EXPECT_DOUBLE_EQ(top.distance_m, 3.5);
  EXPECT_DOUBLE_EQ(ParseCamera("top:dist=6,fov=60").fov_deg, 60.0);
}

TEST(RenderCamera, RefusesBadTextsNamingTheProblem) {
  const auto message = [](const char* text) {
    try {
      ParseCamera(text);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("sideways").find("unknown camera"), std::string::npos);
  EXPECT_NE(message("top:az=3").find("keys: dist, fov"), std::string::npos);  // top has no az
  EXPECT_NE(message("orbit:az=1,az=2").find("twice"), std::string::npos);
  EXPECT_NE(message("orbit:el=abc").find("not a number"), std::string::npos);
  EXPECT_NE(message("orbit:el=90").find("el"), std::string::npos);
  EXPECT_NE(message("follow:dist=0.1").find("dist"), std::string::npos);
  EXPECT_NE(message("fixed:x=0,y=1,z=0.15,tx=0,ty=1,tz=0.15").find("apart"), std::string::npos);
  EXPECT_NE(message("orbit:").find("unknown item"), std::string::npos);
}

TEST(RenderCamera, FormatParsesBackToTheSameCamera) {
  for (const char* text : {"follow", "orbit:az=10.5,el=-5,dist=7", "fixed:x=1,y=2,z=3", "top"}) {
    const Camera c = ParseCamera(text);
    const Camera back = ParseCamera(FormatCamera(c));
    EXPECT_EQ(back.mode, c.mode) << text;
    EXPECT_EQ(FormatCamera(back), FormatCamera(c)) << text;
  }
  EXPECT_EQ(FormatCamera(ParseCamera("orbit:az=10.5")), "orbit:az=10.5,el=26,dist=2.8,fov=45");
}

TEST(RenderCamera, FollowTurnsWithTheHeadingAndOrbitDoesNot) {
  SegmentPose body{{1.0, 2.0, 0.1}, Eigen::Quaterniond::Identity()};
  const Camera follow = ParseCamera("follow:az=-90,el=0,dist=3");
  const Camera orbit = ParseCamera("orbit:az=-90,el=0,dist=3");
  // Walking along +Y: both look from 3 m behind (−Y).
  EXPECT_LT((ViewOf(follow, body).eye - Vector3d(1.0, -1.0, 0.1)).norm(), 1e-9);
  EXPECT_LT((ViewOf(orbit, body).eye - Vector3d(1.0, -1.0, 0.1)).norm(), 1e-9);
  // Turned 90° left (facing −X): follow moves behind it (+X), orbit stays.
  body.orientation = Eigen::AngleAxisd(0.5 * M_PI, Vector3d::UnitZ());
  EXPECT_LT((ViewOf(follow, body).eye - Vector3d(4.0, 2.0, 0.1)).norm(), 1e-9);
  EXPECT_LT((ViewOf(orbit, body).eye - Vector3d(1.0, -1.0, 0.1)).norm(), 1e-9);
  EXPECT_EQ(ViewOf(follow, body).target, body.position);
}

TEST(RenderCamera, ProjectionPutsTheTargetInTheMiddleAndYUpInTheTopView) {
  const SegmentPose body{{0.5, -1.0, 0.12}, Eigen::Quaterniond::Identity()};
  const FrameSize size{640, 480};
  for (const char* text : {"follow", "orbit:az=40", "top", "fixed"}) {
    const CameraView view = ViewOf(ParseCamera(text), body);
    const auto p = ProjectToPixel(view, size, view.target);
    ASSERT_TRUE(p.has_value()) << text;
    EXPECT_NEAR(p->x(), 320.0, 1e-6) << text;
    EXPECT_NEAR(p->y(), 240.0, 1e-6) << text;
    EXPECT_FALSE(ProjectToPixel(view, size, view.eye + (view.eye - view.target)).has_value())
        << text << ": a point behind the eye";
  }
  const CameraView top = ViewOf(ParseCamera("top"), body);
  const auto ahead = ProjectToPixel(top, size, body.position + Vector3d(0.0, 1.0, 0.0));
  const auto right = ProjectToPixel(top, size, body.position + Vector3d(1.0, 0.0, 0.0));
  EXPECT_LT(ahead->y(), 240.0) << "+Y is up in the picture";
  EXPECT_GT(right->x(), 320.0) << "+X is to the right";
  // 45° vertical field of view at 3.5 m: 1 m is 480 / (2 · 3.5 · tan 22.5°) pixels.
  EXPECT_NEAR(240.0 - ahead->y(), 480.0 / (7.0 * std::tan(M_PI / 8)), 1e-6);
}

TEST(RenderCamera, OtherClippingPlanesChangeOnlyTheDepths) {
  const CameraView view = ViewOf(ParseCamera("follow"), {{0.0, 0.0, 0.1}, {1, 0, 0, 0}});
  const FrameSize size{640, 480};
  const Eigen::Matrix4d standard = ProjectionMatrix(view, size) * ViewMatrix(view);
  const Eigen::Matrix4d tight = ProjectionMatrix(view, size, 2.0, 4.0) * ViewMatrix(view);
  const auto ndc = [](const Eigen::Matrix4d& m, const Vector3d& p) {
    const Eigen::Vector4d c = m * p.homogeneous();
    return Vector3d(c.x() / c.w(), c.y() / c.w(), c.z() / c.w());
  };
  for (const Vector3d p : {Vector3d(0.3, -0.2, 0.0), Vector3d(-0.4, 0.5, 0.3), view.target}) {
    const Vector3d a = ndc(standard, p), b = ndc(tight, p);
    EXPECT_NEAR(a.x(), b.x(), 1e-12);
    EXPECT_NEAR(a.y(), b.y(), 1e-12);
    EXPECT_GT(b.z(), -1.0);  // 2.8 m away: between the tight planes
    EXPECT_LT(b.z(), 1.0);
    EXPECT_GT(std::abs(a.z() - b.z()), 0.01) << "the depths differ";
  }
  // The planes themselves: depth −1 at the near one, +1 at the far one.
  const Vector3d forward = (view.target - view.eye).normalized();
  EXPECT_NEAR(ndc(tight, view.eye + 2.0 * forward).z(), -1.0, 1e-9);
  EXPECT_NEAR(ndc(tight, view.eye + 4.0 * forward).z(), 1.0, 1e-9);
}

}  // namespace
}  // namespace hexapod::render
