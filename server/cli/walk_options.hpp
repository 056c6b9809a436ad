#pragma once
// The options that define one walk (preset, seed, solver, terrain, joints, ...), shared by the
// subcommands that run one: simulate and render.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sim/engine/simulation.hpp"

namespace hexapod::cli {

struct WalkOptions {
  std::string preset = "default";
  std::uint32_t seed = 1;
  std::string solver = "step";
  int quick_iterations = 20;
  double dt_s = 0.005;
  double contact_threshold_n = PhysicsConfig{}.contact_threshold_n;
  std::string start = "stand";
  double stand_s = -1.0;
  bool no_walk = false;
  std::string gait_file;
  std::string terrain = "flat";
  std::vector<std::string> joints;  ///< --joint texts, in order
};

/// Adds --preset, --seed, --solver, --quick-iterations, --dt, --contact-threshold, --start,
/// --stand-seconds, --no-walk, --gait, --terrain and --joint to `app`, filling `o`.
void AddWalkOptions(CLI::App& app, WalkOptions& o);

/// The scenario the options describe (reads the gait file). Throws std::invalid_argument naming
/// the problem.
Scenario BuildScenario(const WalkOptions& o);

/// The scenario's simulation with the --joint controllers in place (applied at the first step).
/// Throws std::invalid_argument naming the problem.
std::unique_ptr<Simulation> BuildWalk(const WalkOptions& o, const Scenario& scenario);

}  // namespace hexapod::cli
