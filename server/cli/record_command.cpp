// `hexapod record`: a PID walk (or stand, or stand-up from lying) recorded as LCNN training data
// (inputs and torque per joint).

#include <cstdio>
#include <memory>

#include "server/cli/command.hpp"
#include "server/cli/joint_specs.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/progress.hpp"
#include "server/jobs/record_job.hpp"

namespace hexapod::cli {
namespace {

struct RecordOptions {
  double seconds = 20.0;
  std::uint32_t seed = 1;
  std::string preset = "default";
  std::string start = "stand";  // spelt as `hexapod simulate --start`
  bool no_walk = false;         // as `hexapod simulate --no-walk`
  std::vector<std::string> drive;
  std::string out;
};

int RunRecord(const RecordOptions& o) {
  Scenario scenario;
  scenario.preset = o.preset;
  scenario.physics.seed = o.seed;
  scenario.start = o.start == "lying" ? StartPose::kLying : StartPose::kStand;
  scenario.walk = !o.no_walk;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<PendingFile> file;
  try {
    sim = std::make_unique<Simulation>(scenario);
    std::vector<JointAssignment> assignments;
    for (const auto& d : o.drive) assignments.push_back(ParseJointAssignment(d));
    ApplyJointAssignments(assignments, sim->controllers());
    file = std::make_unique<PendingFile>(o.out);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod record: %s\n", e.what());
    return kExitBadInput;
  }
  // With --drive, the torques recorded are the preset PIDs' answers to the states the driven
  // walk visits (DAgger): what a learnt controller needs to recover from its own mistakes.
  ProgressBar bar("record", o.seconds, "s");
  const std::int64_t rows =
      jobs::RecordTrainingData(*sim, file->stream(), o.seconds, !o.drive.empty(),
                               [&](const Simulation& s) { bar.Update(s.time_s()); });
  bar.Finish();
  if (const auto& d = sim->divergence()) {
    std::fprintf(stderr, "hexapod record: diverged at t = %.3f s: %s; partial data in %s\n", d->t_s,
                 d->reason.c_str(), file->partial_path().c_str());
    return kExitDiverged;
  }
  file->Commit();
  std::printf("%lld rows (%g s %s from %s at %g s per step, preset %s) -> %s\n",
              static_cast<long long>(rows), o.seconds, o.no_walk ? "standing" : "walking",
              o.start.c_str(), scenario.physics.dt_s, o.preset.c_str(), o.out.c_str());
  return kExitOk;
}

}  // namespace

Command AddRecordCommand(CLI::App& root) {
  auto o = std::make_shared<RecordOptions>();
  CLI::App* app = root.add_subcommand(
      "record",
      "Record a PID walk (or stand) as LCNN training data: every joint's inputs and torque");
  app->add_option("--seconds", o->seconds, "Simulated duration")
      ->capture_default_str()
      ->check(CLI::Range(0.005, 3600.0));
  app->add_option("--seed", o->seed, "Seed of the run")->capture_default_str();
  app->add_option("--preset", o->preset, "PID gain preset")
      ->capture_default_str()
      ->check(CLI::IsMember(PresetNames()));
  app->add_option("--start", o->start,
                  "Start pose: stand, or lying on the ground (the robot stands up first: varied "
                  "states)")
      ->capture_default_str()
      ->check(CLI::IsMember({"stand", "lying"}));
  app->add_flag("--no-walk", o->no_walk, "Only stand: hold the stance START pose");
  app->add_option("--drive", o->drive,
                  "Drive joints with other controllers (e.g. leg1.hip1=lcnn:m.json) while the "
                  "preset's PIDs label every row")
      ->type_name("JOINT=KIND:ARGS");
  app->add_option("--out", o->out, "CSV (columns in docs/data.md)")->required();
  return {app, [o] { return RunRecord(*o); }};
}

}  // namespace hexapod::cli
