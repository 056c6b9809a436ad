#pragma once
// The discrete PID of SPEC §4.1: pure math (PidGains + Pid), wrapped as a JointController.

#include <optional>
#include <string>

#include "sim/control/joint_controller.hpp"

namespace hexapod {

struct PidGains {
  double kp = 0.0;                       ///< N·m/rad
  double ki = 0.0;                       ///< N·m/(rad·s)
  double kd = 0.0;                       ///< N·m·s/rad
  std::optional<double> torque_limit;    ///< |torque| clamp (N·m); off by default
  std::optional<double> integral_limit;  ///< |Σ e·Δt| clamp (rad·s); off by default

  /// Throws std::invalid_argument when a gain is negative or not finite; `where` names the joint.
  void Validate(const std::string& where) const;
};

/// The three terms of the last update, for step responses and plots.
struct PidTerms {
  double p = 0.0, i = 0.0, d = 0.0;
  double torque = 0.0;  ///< after the optional torque limit
};

/// torque = Kp·e + Ki·Σ(e·Δt) + Kd·(e − e_prev)/Δt, e = target − angle.
/// The derivative is zero during the first 2 steps of a run and the first 3 steps after the
/// target changes (a stale e_prev would spike). The integral survives target changes (it holds
/// load); Reset() clears it.
class Pid {
 public:
  static constexpr int kRunStartQuietSteps = 2;
  static constexpr int kTargetChangeQuietSteps = 3;

  explicit Pid(const PidGains& gains = {}) : gains_(gains) {}

  double Update(double target, double angle, double dt_s);
  void Reset();
  /// New gains take effect at the next Update; the integral is kept.
  void set_gains(const PidGains& gains) { gains_ = gains; }
  const PidGains& gains() const { return gains_; }
  const PidTerms& last_terms() const { return terms_; }
  double integral() const { return integral_; }

 private:
  PidGains gains_;
  PidTerms terms_;
  double integral_ = 0.0;
  double prev_error_ = 0.0;
  double prev_target_ = 0.0;
  bool started_ = false;
  int quiet_steps_ = kRunStartQuietSteps;
};

class PidController final : public JointController {
 public:
  explicit PidController(const PidGains& gains) : pid_(gains) {}
  double Update(const JointInput& in) override {
    return pid_.Update(in.target, in.Angle(), in.dt_s);
  }
  void Reset() override { pid_.Reset(); }
  std::string_view Kind() const override { return "pid"; }
  std::unique_ptr<JointController> Clone() const override {
    return std::make_unique<PidController>(*this);
  }
  Pid& pid() { return pid_; }
  const Pid& pid() const { return pid_; }

 private:
  Pid pid_;
};

}  // namespace hexapod
