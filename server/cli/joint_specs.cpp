#include "server/cli/joint_specs.hpp"

#include <stdexcept>

#include "sim/model/robot_spec.hpp"

namespace hexapod::cli {

std::vector<int> ParseJointSelector(std::string_view selector) { return SelectJoints(selector); }

JointAssignment ParseJointAssignment(std::string_view text) {
  const auto eq = text.find('=');
  if (eq == std::string_view::npos) {
    throw std::invalid_argument("--joint '" + std::string(text) +
                                "': expected JOINT=KIND:ARGS, e.g. leg1.hip1=pid:18,27,0.3");
  }
  JointAssignment a;
  a.text = std::string(text);
  try {
    a.joints = ParseJointSelector(text.substr(0, eq));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--joint '" + a.text + "': " + e.what());
  }
  const std::string_view rest = text.substr(eq + 1);
  const auto colon = rest.find(':');
  a.kind = std::string(rest.substr(0, colon));
  a.args = colon == std::string_view::npos ? "" : std::string(rest.substr(colon + 1));
  if (a.kind.empty())
    throw std::invalid_argument("--joint '" + a.text + "': missing controller kind");
  return a;
}

void ApplyJointAssignments(const std::vector<JointAssignment>& assignments, ControllerSet& set) {
  // Build every controller first so that one bad option leaves the set untouched.
  const auto& registry = ControllerRegistry::Instance();
  std::vector<std::pair<int, std::unique_ptr<JointController>>> made;
  for (const auto& a : assignments) {
    for (int joint : a.joints) {
      try {
        made.emplace_back(joint, registry.Create(a.kind, a.args, joint));
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--joint '" + a.text + "': " + e.what());
      }
    }
  }
  for (auto& [joint, controller] : made) set.RequestSwap(joint, std::move(controller));
}

}  // namespace hexapod::cli
