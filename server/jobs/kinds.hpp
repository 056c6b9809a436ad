#pragma once
// The job kinds behind RunJob(): each checks its spec (beyond the schema) and runs it. Every
// function gets the spec with its schema's defaults filled in (WithDefaults). Internal to
// server/jobs.

#include <nlohmann/json.hpp>
#include <string_view>

#include "server/jobs/job_support.hpp"

namespace hexapod::jobs {

struct JobKind {
  std::string_view name;    ///< the spec's "kind"
  std::string_view schema;  ///< its schema, e.g. "job_sweep"
  /// The spec with every default filled in, as the runner reads it and the result reports it;
  /// null: WithDefaults(spec, schema).
  nlohmann::json (*normalize)(const nlohmann::json& spec);
  /// Checks what the schema cannot (cross-field rules, the sim's own validation, references);
  /// throws JobInputError naming the field. Cheap: reads no data files.
  void (*check)(const nlohmann::json& spec, const Resolver& resolve);
  /// Runs the job: artifacts through `run`, returns the kind's result keys.
  nlohmann::json (*run)(const nlohmann::json& spec, JobRun& run);
};

void CheckSimulateJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunSimulateJob(const nlohmann::json& spec, JobRun& run);
void CheckSweepJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunSweepJob(const nlohmann::json& spec, JobRun& run);
void CheckStepResponseJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunStepResponseJob(const nlohmann::json& spec, JobRun& run);
void CheckTerrainSuiteJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunTerrainSuiteJob(const nlohmann::json& spec, JobRun& run);
void CheckRecordJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunRecordJob(const nlohmann::json& spec, JobRun& run);
void CheckTrainJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunTrainJob(const nlohmann::json& spec, JobRun& run);
nlohmann::json NormalizeStudyJob(const nlohmann::json& spec);
void CheckStudyJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunStudyJob(const nlohmann::json& spec, JobRun& run);
nlohmann::json NormalizeEvolveJob(const nlohmann::json& spec);
void CheckEvolveJob(const nlohmann::json& spec, const Resolver& resolve);
nlohmann::json RunEvolveJob(const nlohmann::json& spec, JobRun& run);

}  // namespace hexapod::jobs
