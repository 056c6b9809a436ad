// RunJob: schema → the kind's defaults → the kind's runner → result.json. The kinds live in
// the other files of server/jobs; this file only dispatches and wraps.

#include "server/jobs/job_runner.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <stdexcept>

#include "api/schema.hpp"
#include "server/jobs/kinds.hpp"

namespace hexapod::jobs {
namespace {

using nlohmann::json;

constexpr JobKind kKinds[] = {
    {"simulate", "job_simulate", nullptr, CheckSimulateJob, RunSimulateJob},
    {"sweep", "job_sweep", nullptr, CheckSweepJob, RunSweepJob},
    {"step_response", "job_step_response", nullptr, CheckStepResponseJob, RunStepResponseJob},
    {"terrain_suite", "job_terrain_suite", nullptr, CheckTerrainSuiteJob, RunTerrainSuiteJob},
    {"record", "job_record", nullptr, CheckRecordJob, RunRecordJob},
    {"train", "job_train", nullptr, CheckTrainJob, RunTrainJob},
    {"study", "job_study", NormalizeStudyJob, CheckStudyJob, RunStudyJob},
    {"evolve", "job_evolve", NormalizeEvolveJob, CheckEvolveJob, RunEvolveJob},
};

// The schema, then the kind. Throws api::SchemaError listing every problem.
const JobKind& KindOf(const json& spec) {
  api::Validate("job_spec", spec);
  const std::string kind = spec.at("kind").get<std::string>();
  const auto it = std::find_if(std::begin(kKinds), std::end(kKinds),
                               [&](const JobKind& k) { return k.name == kind; });
  if (it == std::end(kKinds)) throw JobInputError("kind: unknown job kind '" + kind + "'");
  return *it;
}

json Normalize(const JobKind& kind, const json& spec) {
  return kind.normalize ? kind.normalize(spec) : WithDefaults(spec, kind.schema);
}

}  // namespace

std::vector<std::string> JobKinds() {
  std::vector<std::string> kinds;
  for (const auto& k : kKinds) kinds.emplace_back(k.name);
  return kinds;
}

void ValidateJobSpec(const json& spec, const Resolver& resolve) {
  const JobKind& kind = KindOf(spec);
  kind.check(Normalize(kind, spec), resolve);
}

JobOutcome RunJob(const json& spec, const JobContext& ctx) {
  const auto t0 = std::chrono::steady_clock::now();
  const JobKind* kind = nullptr;
  try {
    kind = &KindOf(spec);
  } catch (const api::SchemaError& e) {
    throw JobInputError(e.what());
  }
  const json normalized = Normalize(*kind, spec);
  // Not the spec's fault: an artifact that cannot be written must not read as bad input below.
  std::error_code ec;
  if (!std::filesystem::is_directory(ctx.out_dir, ec)) {
    throw std::runtime_error("the output directory '" + ctx.out_dir.string() + "' does not exist");
  }

  JobRun run(ctx);
  run.Progress(0.0, "starting");
  json result;
  try {
    result = kind->run(normalized, run);
  } catch (const JobInputError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    // What the sim rejects while building (a model file, a data file) is the spec's fault.
    throw JobInputError(e.what());
  }
  run.CheckCancel();

  // The kind's document (what its CLI command writes) plus "job" and "timing".
  json artifacts = json::array();
  for (const auto& a : run.artifacts()) {
    artifacts.push_back({{"name", a.name}, {"content_type", a.content_type}, {"role", a.role}});
  }
  result["job"] = {{"kind", kind->name},
                   {"spec", normalized},
                   {"artifacts", artifacts},
                   {"warnings", run.warnings()}};
  result["timing"] = {
      {"wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()}};
  run.WriteArtifact("result.json", "application/json", "data", result.dump(2) + "\n");
  run.Progress(1.0, "done");
  return {std::move(result), run.artifacts()};
}

}  // namespace hexapod::jobs
