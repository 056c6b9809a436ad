#include "server/cli/walk_options.hpp"

#include <fstream>
#include <iterator>
#include <stdexcept>

#include "api/json_codec.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/terrain_spec.hpp"

namespace hexapod::cli {

void AddWalkOptions(CLI::App& app, WalkOptions& o) {
  app.add_option("--preset", o.preset, "PID gain preset")
      ->capture_default_str()
      ->check(CLI::IsMember(PresetNames()));
  app.add_option("--seed", o.seed, "Seed of the run (ODE's RNG)")->capture_default_str();
  app.add_option("--solver", o.solver, "ODE solver: step (exact) or quick (iterative)")
      ->capture_default_str()
      ->check(CLI::IsMember({"step", "quick"}));
  app.add_option("--quick-iterations", o.quick_iterations, "Iterations of the quick solver")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--dt", o.dt_s, "Time step (s)")
      ->capture_default_str()
      ->check(CLI::Range(1e-4, 0.05));
  app.add_option("--contact-threshold", o.contact_threshold_n,
                 "A foot is in contact when its vertical force exceeds this (N)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--start", o.start, "Start pose: stand, or lying on the ground")
      ->capture_default_str()
      ->check(CLI::IsMember({"stand", "lying"}));
  app.add_option("--stand-seconds", o.stand_s,
                 "Hold the stance pose this long before walking (default 0.5 s, 3 s from lying)")
      ->check(CLI::Range(0.0, 3600.0));
  app.add_flag("--no-walk", o.no_walk, "Only stand: hold the stance START pose");
  app.add_option("--gait", o.gait_file, "Gait table as JSON (docs/data.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--terrain", o.terrain,
                 "Ground: flat, boxes:height=0.03,seed=4, heightfield:height=0.03,seed=4, "
                 "slope:deg=5 (docs/terrain.md)")
      ->capture_default_str();
  app.add_option("--joint", o.joints,
                 "Joint controller, e.g. leg1.hip1=pid:18,27,0.3 (legN.*, all select several)");
}

Scenario BuildScenario(const WalkOptions& o) {
  Scenario s;
  s.preset = o.preset;
  s.physics.seed = o.seed;
  s.physics.solver = o.solver == "quick" ? Solver::kQuick : Solver::kStep;
  s.physics.quick_iterations = o.quick_iterations;
  s.physics.dt_s = o.dt_s;
  s.physics.contact_threshold_n = o.contact_threshold_n;
  s.start = o.start == "lying" ? StartPose::kLying : StartPose::kStand;
  s.stand_s = o.stand_s;
  s.walk = !o.no_walk;
  s.terrain = ParseTerrainSpec(o.terrain);
  if (!o.gait_file.empty()) {
    std::ifstream in(o.gait_file);
    if (!in) throw std::invalid_argument("cannot read gait file '" + o.gait_file + "'");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.gait = api::GaitParamsFromJson(api::ParseJson(text, o.gait_file));
  }
  s.Validate();
  return s;
}

std::unique_ptr<Simulation> BuildWalk(const WalkOptions& o, const Scenario& scenario) {
  std::vector<JointAssignment> assignments;
  for (const auto& j : o.joints) assignments.push_back(ParseJointAssignment(j));
  auto sim = std::make_unique<Simulation>(scenario);
  ApplyJointAssignments(assignments, sim->controllers());
  return sim;
}

}  // namespace hexapod::cli
