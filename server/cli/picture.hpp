#pragma once
// The optional --picture of every command, drawn the same way everywhere.

#include <cstdio>
#include <exception>
#include <functional>
#include <string>
#include <string_view>

#include "server/cli/command.hpp"

namespace hexapod::cli {

/// Runs `draw` when `path` is set and says where the picture went. A failure (no gnuplot, a
/// directory that cannot be written) is reported and gives kExitFailure; the command's other
/// outputs are written before, so nothing else is lost.
inline int WriteOptionalPicture(std::string_view command, const std::string& path,
                                const std::function<void()>& draw) {
  if (path.empty()) return kExitOk;
  try {
    draw();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hexapod %.*s: no picture: %s\n", static_cast<int>(command.size()),
                 command.data(), e.what());
    return kExitFailure;
  }
  std::printf("picture -> %s\n", path.c_str());
  return kExitOk;
}

}  // namespace hexapod::cli
