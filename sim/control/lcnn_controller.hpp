#pragma once
// A joint controller that runs a trained LCNN (SPEC §4.2): it sees only its leg's joint angles,
// foot force and (9-input form) joint rates, never its target, and outputs a torque.

#include <array>
#include <memory>

#include "sim/control/joint_controller.hpp"
#include "sim/learn/lcnn.hpp"

namespace hexapod {

/// The LCNN's inputs for a joint: [hip1, hip2, knee angles (deg), foot Fx, Fy, Fz (N),
/// hip1, hip2, knee rates (deg/s)]; the 6-input form uses the first six. The user-facing
/// Hip-1 convention already gives every leg the same frame (0 = radial, + = toward +Y), so the
/// per-leg Hip-1 offset of SPEC §4.2 is zero.
inline constexpr int kLcnnMaxInputs = 9;
std::array<double, kLcnnMaxInputs> LcnnInputs(const JointInput& in);

class LcnnController final : public JointController {
 public:
  /// Throws std::invalid_argument when the model is invalid or has neither 6 nor 9 inputs.
  explicit LcnnController(LcnnModel model);
  double Update(const JointInput& in) override;
  void Reset() override {}  // stateless
  std::string_view Kind() const override { return "lcnn"; }
  std::unique_ptr<JointController> Clone() const override;
  const LcnnModel& model() const { return model_; }

 private:
  LcnnModel model_;  // a few kB: clones copy it
};

}  // namespace hexapod
