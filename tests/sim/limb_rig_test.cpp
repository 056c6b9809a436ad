#include "sim/physics/limb_rig.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace hexapod {
namespace {

TEST(LimbRig, HangsStillWithoutTorque) {
  LimbRig rig(LimbRigSpec{});
  for (int i = 0; i < 400; ++i) rig.Step(0.0);
  EXPECT_NEAR(rig.angle(), 0.0, 1e-9);
  EXPECT_NEAR(rig.FreeEnd().z(), 1.0 - 0.45, 1e-9);
}

TEST(LimbRig, PositiveTorqueLiftsTheBarOutward) {
  LimbRig rig(LimbRigSpec{});
  const Eigen::Vector3d start = rig.FreeEnd();
  for (int i = 0; i < 40; ++i) rig.Step(2.0);
  EXPECT_GT(rig.angle(), 0.1);
  EXPECT_GT(rig.rate(), 0.0);
  const Eigen::Vector3d end = rig.FreeEnd();
  EXPECT_LT(end.x(), start.x() - 0.02);  // outward: Leg-5 points along −X
  EXPECT_GT(end.z(), start.z() + 0.005);
  EXPECT_NEAR(end.y(), 0.0, 1e-9);  // the hinge axis is world Y
}

TEST(LimbRig, SwingsWithThePendulumPeriod) {
  const LimbRigSpec spec;
  const double inertia = spec.InertiaAboutHinge();
  EXPECT_NEAR(inertia, spec.mass_kg * spec.length_m * spec.length_m / 3.0, 0.02 * inertia);
  LimbRig rig(spec);
  // Kick it a little, then time the zero crossings of the angle.
  rig.Step(0.3);
  std::vector<double> crossings;
  double prev = rig.angle();
  for (int k = 1; k < 2000; ++k) {
    rig.Step(0.0);
    const double a = rig.angle();
    if (prev > 0.0 && a <= 0.0) crossings.push_back(k * spec.dt_s);
    prev = a;
  }
  ASSERT_GE(crossings.size(), 3u);
  const double period =
      (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
  const double expected =
      2.0 * std::numbers::pi * std::sqrt(inertia / (spec.mass_kg * 9.81 * 0.5 * spec.length_m));
  EXPECT_NEAR(period, expected, 0.01 * expected);
}

TEST(LimbRig, RejectsABarThatWouldReachTheGround) {
  LimbRigSpec spec;
  spec.length_m = 1.2;
  EXPECT_THROW(LimbRig{spec}, std::invalid_argument);
  spec = LimbRigSpec{};
  spec.mass_kg = 0.0;
  EXPECT_THROW(LimbRig{spec}, std::invalid_argument);
}

}  // namespace
}  // namespace hexapod
