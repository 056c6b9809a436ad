#include "sim/control/controller_set.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace hexapod {
namespace {

// The default preset, per joint kind: kp (N·m/rad), ki (N·m/(rad·s)), kd (N·m·s/rad), torque
// limit (N·m), integral limit (rad·s). Found by docs/experiments/tune_default_gains.py and kept at
// the 4 significant digits it evaluated; docs/experiments.md tells how and what they do.
const PidGains kDefaultHip1{14.0, 98.3, 0.6338, 23.55, 0.03968};
const PidGains kDefaultHip2{108.1, 20.16, 0.1234, 76.33, 0.1476};
const PidGains kDefaultKnee{41.93, 55.93, 0.183, 9.594, 0.01497};

}  // namespace

ControllerSet::ControllerSet() : ControllerSet(PresetGains("default")) {}

ControllerSet::ControllerSet(const std::array<PidGains, kJointCount>& gains) {
  for (int j = 0; j < kJointCount; ++j) slots_[j] = std::make_unique<PidController>(gains[j]);
  pending_.reserve(kJointCount);
}

ControllerSet::ControllerSet(const ControllerSet& other) {
  for (int j = 0; j < kJointCount; ++j) slots_[j] = other.slots_[j]->Clone();
  pending_.reserve(kJointCount);
  for (const auto& r : other.pending_) {
    pending_.push_back({r.joint, r.controller ? r.controller->Clone() : nullptr, r.gains});
  }
}

ControllerSet& ControllerSet::operator=(const ControllerSet& other) {
  if (this != &other) *this = ControllerSet(other);
  return *this;
}

void ControllerSet::RequestSwap(int joint, std::unique_ptr<JointController> controller) {
  if (joint < 0 || joint >= kJointCount || !controller) {
    throw std::invalid_argument("controller swap: bad joint or empty controller");
  }
  pending_.push_back({joint, std::move(controller), {}});
}

void ControllerSet::RequestGains(int joint, const PidGains& gains) {
  if (joint < 0 || joint >= kJointCount) throw std::invalid_argument("gains: bad joint index");
  gains.Validate(JointName(joint));
  pending_.push_back({joint, nullptr, gains});
}

int ControllerSet::ApplyPending() {
  const int n = static_cast<int>(pending_.size());
  for (auto& r : pending_) {
    if (r.controller) {
      slots_[r.joint] = std::move(r.controller);
    } else if (auto* pid = dynamic_cast<PidController*>(slots_[r.joint].get())) {
      pid->pid().set_gains(r.gains);
    } else {
      slots_[r.joint] = std::make_unique<PidController>(r.gains);
    }
  }
  pending_.clear();  // keeps capacity
  return n;
}

void ControllerSet::ResetAll() {
  for (auto& s : slots_) s->Reset();
}

ControllerRegistry& ControllerRegistry::Instance() {
  static ControllerRegistry registry;
  return registry;
}

ControllerRegistry::ControllerRegistry() {
  Register("pid", [](std::string_view args, int joint) -> std::unique_ptr<JointController> {
    return std::make_unique<PidController>(ParsePidGains(args, JointName(joint)));
  });
}

void ControllerRegistry::Register(std::string kind, Factory factory) {
  factories_[std::move(kind)] = std::move(factory);
}

std::unique_ptr<JointController> ControllerRegistry::Create(std::string_view kind,
                                                            std::string_view args,
                                                            int joint) const {
  const auto it = factories_.find(kind);
  if (it == factories_.end()) {
    std::string known;
    for (const auto& [name, _] : factories_) known += (known.empty() ? "" : ", ") + name;
    throw std::invalid_argument("unknown controller kind '" + std::string(kind) +
                                "' (known: " + known + ")");
  }
  return it->second(args, joint);
}

std::vector<std::string> ControllerRegistry::Kinds() const {
  std::vector<std::string> kinds;
  for (const auto& [name, _] : factories_) kinds.push_back(name);
  return kinds;
}

PidGains ParsePidGains(std::string_view text, const std::string& where) {
  const auto usage = [&] {
    return where + ": PID gains must be 'kp,ki,kd[,torque_limit[,integral_limit]]', got '" +
           std::string(text) + "'";
  };
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t end = std::min(text.find(',', pos), text.size());
    const std::string_view field = text.substr(pos, end - pos);
    double x = 0.0;
    const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), x);
    if (field.empty() || ec != std::errc() || ptr != field.data() + field.size()) {
      throw std::invalid_argument(where + ": '" + std::string(field) +
                                  "' is not a number in PID gains '" + std::string(text) + "'");
    }
    v.push_back(x);
    pos = end + 1;
  }
  if (v.size() < 3 || v.size() > 5) throw std::invalid_argument(usage());
  PidGains gains{v[0], v[1], v[2], std::nullopt, std::nullopt};
  if (v.size() > 3) gains.torque_limit = v[3];
  if (v.size() > 4) gains.integral_limit = v[4];
  gains.Validate(where);
  return gains;
}

std::array<PidGains, kJointCount> PresetGains(std::string_view name) {
  std::array<PidGains, kJointCount> gains{};
  if (name == "study") {
    gains.fill(PidGains{6.0, 9.0, 0.1, std::nullopt, std::nullopt});
    return gains;
  }
  if (name == "default") {
    // Chosen by the stand test and the gain sweep; see docs/experiments.md.
    const std::array<PidGains, kJointsPerLeg> per_kind = {kDefaultHip1, kDefaultHip2, kDefaultKnee};
    for (int j = 0; j < kJointCount; ++j) gains[j] = per_kind[static_cast<int>(KindOf(j))];
    return gains;
  }
  throw std::invalid_argument("unknown preset '" + std::string(name) + "' (known: default, study)");
}

std::vector<std::string> PresetNames() { return {"default", "study"}; }

}  // namespace hexapod
