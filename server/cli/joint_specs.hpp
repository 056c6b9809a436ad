#pragma once
// `--joint SELECTOR=KIND:ARGS` parsing: leg1.hip1=pid:18,27,0.3, leg2.*=..., all=...

#include <string>
#include <string_view>
#include <vector>

#include "sim/control/controller_set.hpp"

namespace hexapod::cli {

struct JointAssignment {
  std::vector<int> joints;  ///< flat joint indices the selector names
  std::string kind;         ///< registry kind: "pid", ...
  std::string args;         ///< the kind's argument text
  std::string text;         ///< the option as given, for messages and run records
};

/// SelectJoints (sim/model): "leg3.knee", "leg3" or "leg3.*", "knee" (all legs), "all".
std::vector<int> ParseJointSelector(std::string_view selector);
/// Throws std::invalid_argument naming the problem.
JointAssignment ParseJointAssignment(std::string_view text);
/// Builds each assignment's controllers through the registry and queues them on `set`, in order
/// (later options override earlier ones). Throws std::invalid_argument on bad arguments, leaving
/// `set` untouched.
void ApplyJointAssignments(const std::vector<JointAssignment>& assignments, ControllerSet& set);

}  // namespace hexapod::cli
