// The LCNN acceptance walk: Leg-1's Hip-1 on a trained network, the other 17 joints on
// PID (model made by docs/experiments/lcnn_leg1_hip1.sh).

#include <gtest/gtest.h>

#include "api/lcnn_codec.hpp"
#include "sim/control/lcnn_controller.hpp"
#include "sim/experiments/walk_comparison.hpp"

namespace hexapod {
namespace {

TEST(LcnnWalk, Leg1Hip1OnItsNetworkWalksLikeThePid) {
  const LcnnController lcnn(
      api::LoadLcnnModel(std::string(HEXAPOD_SOURCE_DIR) + "/tests/testdata/leg1_hip1_lcnn.json"));
  const int joint = JointIndex(1, JointKind::kHip1);
  const WalkComparison r = CompareWalks(Scenario{}, 40.0, {{joint, &lcnn}});
  EXPECT_FALSE(r.swapped_divergence.has_value());
  EXPECT_FALSE(r.swapped.fell);
  EXPECT_GE(r.swapped.distance_m, 0.8 * r.baseline.distance_m);
  const JointComparison& c = r.joints.at(joint);
  // The figure: the raw 40 s angle series, step by step. It needs the swapped walk to keep
  // in step with the PID walk — the same number of simulation steps per gait phase once the start
  // has settled — not just a similar cycle (docs/lcnn.md).
  EXPECT_GE(c.angle.correlation, 0.9);
  // Through a gait cycle the joint moves as under PID.
  EXPECT_GE(c.angle_profile.correlation, 0.9);
  EXPECT_GE(c.angle_profile.swapped_cycles, 20);
}

}  // namespace
}  // namespace hexapod
