#include "sim/control/pid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace hexapod {

void PidGains::Validate(const std::string& where) const {
  auto check = [&](const char* name, double v) {
    if (!std::isfinite(v) || v < 0.0) {
      throw std::invalid_argument(where + ": " + name + " must be a finite number >= 0, got " +
                                  std::to_string(v));
    }
  };
  check("kp", kp);
  check("ki", ki);
  check("kd", kd);
  if (torque_limit && !(*torque_limit > 0.0 && std::isfinite(*torque_limit))) {
    throw std::invalid_argument(where + ": torque_limit must be > 0");
  }
  if (integral_limit && !(*integral_limit > 0.0 && std::isfinite(*integral_limit))) {
    throw std::invalid_argument(where + ": integral_limit must be > 0");
  }
}

double Pid::Update(double target, double angle, double dt_s) {
  const double error = target - angle;
  if (started_ && target != prev_target_) quiet_steps_ = kTargetChangeQuietSteps;

  integral_ += error * dt_s;
  if (gains_.integral_limit) {
    integral_ = std::clamp(integral_, -*gains_.integral_limit, *gains_.integral_limit);
  }

  terms_.p = gains_.kp * error;
  terms_.i = gains_.ki * integral_;
  terms_.d = quiet_steps_ > 0 ? 0.0 : gains_.kd * (error - prev_error_) / dt_s;
  if (quiet_steps_ > 0) --quiet_steps_;

  double torque = terms_.p + terms_.i + terms_.d;
  if (gains_.torque_limit) torque = std::clamp(torque, -*gains_.torque_limit, *gains_.torque_limit);
  terms_.torque = torque;

  prev_error_ = error;
  prev_target_ = target;
  started_ = true;
  return torque;
}

void Pid::Reset() {
  terms_ = {};
  integral_ = 0.0;
  prev_error_ = 0.0;
  prev_target_ = 0.0;
  started_ = false;
  quiet_steps_ = kRunStartQuietSteps;
}

}  // namespace hexapod
