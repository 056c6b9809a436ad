#pragma once
// Per-joint controller slots with swaps applied at a step boundary (cf. ros2_control's
// controller manager: requests are queued and switched between two updates, never during one).

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sim/control/joint_controller.hpp"
#include "sim/control/pid.hpp"

namespace hexapod {

/// The 18 controller slots of the robot. Owned and used by the simulation thread; requests are
/// queued by the same thread (the server's mailbox hands them over) and applied by
/// ApplyPending() at the start of the next step.
class ControllerSet {
 public:
  ControllerSet();
  explicit ControllerSet(const std::array<PidGains, kJointCount>& gains);
  ControllerSet(const ControllerSet& other);
  ControllerSet& operator=(const ControllerSet& other);
  ControllerSet(ControllerSet&&) noexcept = default;
  ControllerSet& operator=(ControllerSet&&) noexcept = default;

  JointController& at(int joint) { return *slots_[joint]; }
  const JointController& at(int joint) const { return *slots_[joint]; }

  /// Replaces the joint's controller at the next step boundary; the new one starts fresh.
  void RequestSwap(int joint, std::unique_ptr<JointController> controller);
  /// New PID gains at the next step boundary. A PID slot keeps its integral (it holds load);
  /// any other kind is replaced by a fresh PID with these gains.
  void RequestGains(int joint, const PidGains& gains);
  /// Applies queued requests in the order made; returns how many. Allocation-free.
  int ApplyPending();
  bool HasPending() const { return !pending_.empty(); }
  void ResetAll();

 private:
  struct Request {
    int joint;
    std::unique_ptr<JointController> controller;  // null: a gains change
    PidGains gains;
  };
  std::array<std::unique_ptr<JointController>, kJointCount> slots_;
  std::vector<Request> pending_;
};

/// Makes a controller of one kind from a text argument ("18,27,0.3" for "pid"). New kinds are
/// one class plus one Register() call (SPEC §4.3).
class ControllerRegistry {
 public:
  using Factory = std::function<std::unique_ptr<JointController>(std::string_view args, int joint)>;
  static ControllerRegistry& Instance();
  void Register(std::string kind, Factory factory);
  /// Throws std::invalid_argument naming the kind or the bad argument.
  std::unique_ptr<JointController> Create(std::string_view kind, std::string_view args,
                                          int joint) const;
  std::vector<std::string> Kinds() const;

 private:
  ControllerRegistry();
  std::map<std::string, Factory, std::less<>> factories_;
};

/// Parses "kp,ki,kd[,torque_limit[,integral_limit]]" (N·m/rad units) into gains; throws
/// std::invalid_argument naming the problem.
PidGains ParsePidGains(std::string_view text, const std::string& where);

/// Named PID gain sets: "default" (chosen by experiment, docs/experiments.md) and "study"
/// (Kp 6, Ki 9, Kd 0.1 everywhere, the thesis' choice). Throws for an unknown name.
std::array<PidGains, kJointCount> PresetGains(std::string_view name);
std::vector<std::string> PresetNames();

}  // namespace hexapod
