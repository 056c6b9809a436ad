// The simulate kind: one walk, its CSV and its metrics.

#include "server/jobs/simulate_job.hpp"

#include <memory>

#include "api/json_codec.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/run_record.hpp"
#include "server/cli/terrain_spec.hpp"
#include "server/jobs/kinds.hpp"

namespace hexapod::jobs {

using nlohmann::json;

json SimulateRecord(double seconds, const std::vector<std::string>& joints,
                    const Scenario& scenario) {
  return cli::RunRecord("simulate", {{"seconds", seconds},
                                     {"seed", scenario.physics.seed},
                                     {"preset", scenario.preset},
                                     {"start", StartPoseName(scenario.start)},
                                     {"stand_s", scenario.StandSeconds()},
                                     {"walk", scenario.walk},
                                     {"joints", joints},
                                     {"terrain", cli::FormatTerrainSpec(scenario.terrain)},
                                     {"physics", api::ToJson(scenario.physics)},
                                     {"gait", api::ToJson(scenario.gait)}});
}

SimulateOutcome RunSimulation(Simulation& sim, double seconds, CsvRecorder* recorder,
                              const json& record,
                              const std::function<void(const Simulation&)>& each_step) {
  if (recorder) recorder->Record(sim);
  SimulateOutcome out;
  out.metrics = RunWalk(sim, seconds, [&](const Simulation& s) {
    if (recorder) recorder->Record(s);
    if (each_step) each_step(s);
  });
  out.document = api::ToJson(out.metrics);
  out.document["run"] = record;
  out.document["completed"] = !sim.divergence().has_value();
  out.document["divergence"] =
      sim.divergence() ? json{{"t_s", sim.divergence()->t_s}, {"reason", sim.divergence()->reason}}
                       : json(nullptr);
  if (recorder) recorder->Flush();
  return out;
}

namespace {

// The scenario of a simulate spec (defaults filled in); throws JobInputError naming the field.
Scenario ScenarioFromSpec(const json& spec) {
  Scenario s;
  s.preset = spec.at("preset").get<std::string>();
  s.physics.seed = spec.at("seed").get<std::uint32_t>();
  s.physics.solver = spec.at("solver") == "quick" ? Solver::kQuick : Solver::kStep;
  s.physics.quick_iterations = spec.at("quick_iterations").get<int>();
  s.physics.dt_s = spec.at("dt_s").get<double>();
  s.physics.contact_threshold_n = spec.at("contact_threshold_n").get<double>();
  s.start = spec.at("start") == "lying" ? StartPose::kLying : StartPose::kStand;
  if (spec.contains("stand_seconds")) s.stand_s = spec["stand_seconds"].get<double>();
  s.walk = spec.at("walk").get<bool>();
  s.terrain = InputCheck("terrain", [&] { return api::TerrainSpecFromJson(spec.at("terrain")); });
  if (spec.contains("gait")) {
    s.gait = InputCheck("gait", [&] { return api::GaitParamsFromJson(spec["gait"]); });
  }
  InputCheck("spec", [&] { s.Validate(); });
  return s;
}

}  // namespace

void CheckSimulateJob(const json& spec, const Resolver& resolve) {
  const Scenario scenario = ScenarioFromSpec(spec);
  // The gait checks what Validate cannot (a stance midpoint out of the IK's reach); the joint
  // choices load their models.
  InputCheck("gait", [&] { TripodGait(scenario.robot, scenario.gait); });
  JointChoicesFromJson(spec.at("joints"), "joints", resolve, static_cast<bool>(resolve));
}

json RunSimulateJob(const json& spec, JobRun& run) {
  const Scenario scenario = ScenarioFromSpec(spec);
  const std::vector<JointChoice> joints =
      JointChoicesFromJson(spec.at("joints"), "joints", run.ctx().resolve);
  auto sim = InputCheck("spec", [&] { return std::make_unique<Simulation>(scenario); });
  ApplyJointChoices(joints, sim->controllers());
  const double seconds = spec.at("seconds").get<double>();

  std::unique_ptr<cli::PendingFile> csv;
  std::unique_ptr<CsvRecorder> recorder;
  if (spec.at("csv").get<bool>()) {
    csv = std::make_unique<cli::PendingFile>(run.Path("simulate.csv"));
    recorder = std::make_unique<CsvRecorder>(csv->stream(), spec.at("every").get<int>());
  }
  char message[64];
  SimulateOutcome out = RunSimulation(
      *sim, seconds, recorder.get(), SimulateRecord(seconds, JointChoiceTexts(joints), scenario),
      [&](const Simulation& s) {
        if (s.steps() % 64 != 0) return;  // cheap enough to check often, not every step
        run.CheckCancel();
        std::snprintf(message, sizeof message, "t = %.1f of %g s", s.time_s(), seconds);
        run.Progress(s.time_s() / seconds, message);
      });
  run.CheckCancel();
  // A diverged walk is a result: its recording up to the divergence is complete as it stands.
  if (csv) {
    csv->Commit();
    run.AddArtifact("simulate.csv", "text/csv", "data");
  }
  run.Progress(1.0, out.document["completed"] ? "done" : "diverged");
  return out.document;
}

}  // namespace hexapod::jobs
