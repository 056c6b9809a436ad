#pragma once
// The run record every output carries (DESIGN §7): which build made it and with what settings.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "server/version.hpp"

namespace hexapod::cli {

/// "hexapod 0.1.0 (commit)": the build, for provenance strings.
inline std::string BuildIdentity() {
  return std::string("hexapod ") + kVersion + " (" + kGitHash + ")";
}

/// {"version", "git", "command"} followed by the command's own settings.
inline nlohmann::json RunRecord(std::string_view command,
                                const nlohmann::json& settings = nlohmann::json::object()) {
  nlohmann::json record = {{"version", kVersion}, {"git", kGitHash}, {"command", command}};
  if (settings.is_object()) record.update(settings);
  return record;
}

}  // namespace hexapod::cli
