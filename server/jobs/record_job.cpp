// The record kind: a PID walk (or stand, or stand-up from lying) as LCNN training data.

#include "server/jobs/record_job.hpp"

#include <cmath>
#include <cstdio>
#include <memory>

#include "server/cli/output_file.hpp"
#include "server/cli/run_record.hpp"
#include "server/jobs/kinds.hpp"
#include "sim/engine/training_data.hpp"

namespace hexapod::jobs {

using nlohmann::json;

std::int64_t RecordTrainingData(Simulation& sim, std::ostream& out, double seconds,
                                bool teacher_labels,
                                const std::function<void(const Simulation&)>& each_step) {
  TrainingDataRecorder recorder =
      teacher_labels ? TrainingDataRecorder(out, ControllerSet(PresetGains(sim.scenario().preset)))
                     : TrainingDataRecorder(out);
  const auto steps = static_cast<std::int64_t>(std::llround(seconds / sim.scenario().physics.dt_s));
  while (sim.steps() < steps && recorder.StepAndRecord(sim)) {
    if (each_step) each_step(sim);
  }
  recorder.Flush();
  return recorder.rows();
}

namespace {

Scenario RecordScenario(const json& spec) {
  Scenario s;
  s.preset = spec.at("preset").get<std::string>();
  s.physics.seed = spec.at("seed").get<std::uint32_t>();
  // The same fields and meaning as the simulate kind's (`--start`, `--no-walk`).
  s.start = spec.at("start") == "lying" ? StartPose::kLying : StartPose::kStand;
  s.walk = spec.at("walk").get<bool>();
  InputCheck("spec", [&] { s.Validate(); });
  return s;
}

}  // namespace

void CheckRecordJob(const json& spec, const Resolver& resolve) {
  RecordScenario(spec);
  JointChoicesFromJson(spec.at("drive"), "drive", resolve, static_cast<bool>(resolve));
}

json RunRecordJob(const json& spec, JobRun& run) {
  const Scenario scenario = RecordScenario(spec);
  const std::vector<JointChoice> drive =
      JointChoicesFromJson(spec.at("drive"), "drive", run.ctx().resolve);
  auto sim = InputCheck("spec", [&] { return std::make_unique<Simulation>(scenario); });
  ApplyJointChoices(drive, sim->controllers());
  const double seconds = spec.at("seconds").get<double>();

  cli::PendingFile csv(run.Path("record.csv"));
  char message[64];
  const std::int64_t rows =
      RecordTrainingData(*sim, csv.stream(), seconds, !drive.empty(), [&](const Simulation& s) {
        if (s.steps() % 64 != 0) return;
        run.CheckCancel();
        std::snprintf(message, sizeof message, "t = %.1f of %g s", s.time_s(), seconds);
        run.Progress(s.time_s() / seconds, message);
      });
  run.CheckCancel();
  // A diverged walk is a result: the rows up to the divergence are good training data.
  csv.Commit();
  run.AddArtifact("record.csv", "text/csv", "data");
  const auto& d = sim->divergence();
  return {{"run", cli::RunRecord("record", {{"seconds", seconds},
                                            {"seed", scenario.physics.seed},
                                            {"preset", scenario.preset},
                                            {"start", StartPoseName(scenario.start)},
                                            {"walk", scenario.walk},
                                            {"drive", JointChoiceTexts(drive)},
                                            {"dt_s", scenario.physics.dt_s}})},
          {"rows", rows},
          {"completed", !d.has_value()},
          {"divergence", d ? json{{"t_s", d->t_s}, {"reason", d->reason}} : json(nullptr)}};
}

}  // namespace hexapod::jobs
