#include "sim/control/lcnn_controller.hpp"

#include <stdexcept>
#include <string>

namespace hexapod {

JointInput LegInput(const SensorFrame& sensors, int leg, double dt_s) {
  JointInput in;
  in.leg = leg;
  in.dt_s = dt_s;
  for (int j = 0; j < kJointsPerLeg; ++j) {
    in.leg_angle[j] = sensors.angle[leg * kJointsPerLeg + j];
    in.leg_rate[j] = sensors.rate[leg * kJointsPerLeg + j];
  }
  in.foot_force = sensors.foot_force[leg];
  return in;
}

std::array<double, kLcnnMaxInputs> LcnnInputs(const JointInput& in) {
  return {RadToDeg(in.leg_angle[0]), RadToDeg(in.leg_angle[1]), RadToDeg(in.leg_angle[2]),
          in.foot_force.x(),         in.foot_force.y(),         in.foot_force.z(),
          RadToDeg(in.leg_rate[0]),  RadToDeg(in.leg_rate[1]),  RadToDeg(in.leg_rate[2])};
}

LcnnController::LcnnController(LcnnModel model) : model_(std::move(model)) {
  model_.Validate();
  const int n = model_.net.shape().inputs;
  if (n != 6 && n != kLcnnMaxInputs) {
    throw std::invalid_argument("an LCNN joint controller needs 6 or 9 inputs, the model has " +
                                std::to_string(n));
  }
}

double LcnnController::Update(const JointInput& in) {
  const auto x = LcnnInputs(in);
  return model_.Predict(x.data());
}

std::unique_ptr<JointController> LcnnController::Clone() const {
  return std::make_unique<LcnnController>(*this);
}

}  // namespace hexapod
