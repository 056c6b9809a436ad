// placeholder until the command lands
#include "server/cli/command.hpp"
namespace hexapod::cli {
Command AddTerrainSuiteCommand(CLI::App& root) {
  CLI::App* app = root.add_subcommand("terrain-suite", "(not yet)");
  return {app, [] { return kExitFailure; }};
}
}  // namespace hexapod::cli
