#pragma once
// Batch jobs: one JSON job spec (api/schemas/job_spec.json) → one runner → a result document and
// artifact files. `hexapod run SPEC.json` and the server's JobManager call the same RunJob(), so a
// job gives the same result and artifacts offline and on the server.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sim/model/progress.hpp"

namespace hexapod::jobs {

class RemoteBackend;  // server/jobs/remote.hpp

/// The job kinds (the spec's "kind"): simulate, sweep, step_response, terrain_suite, record,
/// train, study, evolve.
std::vector<std::string> JobKinds();

/// A file a job wrote into its output directory.
struct Artifact {
  std::string name;          ///< file name inside the output directory, e.g. "sweep.csv"
  std::string content_type;  ///< "text/csv", "image/png", "application/json"
  std::string role;          ///< "data", "picture", "model", "checkpoint", "log"
};

/// Where and how a job runs. Every callback is called on the thread that runs the job.
struct JobContext {
  /// Existing, writable directory for the artifacts (and checkpoints) of this job.
  std::filesystem::path out_dir;
  /// Threads the job may use for its own parallel work (sweeps, evolution, suites); >= 1.
  int workers = 1;
  /// Progress as a fraction 0..1 with a short human message ("generation 40/300, best 0.93").
  /// Called about every 100 ms at most; may be empty.
  std::function<void(double fraction, std::string_view message)> progress;
  /// Set from any thread to stop the job at its next check; may be null.
  const CancelToken* cancel = nullptr;
  /// Turns a reference in the spec (a data file for train/study, a model for simulate's
  /// controllers) into a readable file path. The CLI treats references as paths; the server
  /// resolves "job:ID/ARTIFACT" and "model:ID" and refuses anything else. Throws
  /// JobInputError naming the reference when it cannot be resolved. `what` is "data" or "model".
  std::function<std::filesystem::path(std::string_view ref, std::string_view what)> resolve;
  /// Continue from the checkpoint in out_dir when one is there (jobs that checkpoint: evolve).
  bool resume = false;
  /// Worker processes for the job's batch items (evolve's candidates, sweep's pairs), e.g. the
  /// MPI ranks of `mpirun hexapod run`; null (or no workers): `workers` threads here.
  RemoteBackend* remote = nullptr;
};

/// What a finished job produced.
struct JobOutcome {
  nlohmann::json result;            ///< the job's result document (also written as result.json)
  std::vector<Artifact> artifacts;  ///< every file written, result.json included
};

/// The spec is invalid (schema, ranges, unresolvable reference): the message names the field.
class JobInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};
/// The job stopped because ctx.cancel was set; a checkpoint (if the kind has one) was written.
class JobCancelled : public std::runtime_error {
 public:
  JobCancelled() : std::runtime_error("cancelled") {}
};

/// Checks a spec without running it: schema, kind-specific ranges, references (through
/// ctx.resolve when given). Throws JobInputError (or api::SchemaError, also an
/// std::invalid_argument) naming the first problem. Cheap: the server calls it before accepting.
void ValidateJobSpec(
    const nlohmann::json& spec,
    const std::function<std::filesystem::path(std::string_view, std::string_view)>& resolve = {});

/// Runs the spec to completion. Throws JobInputError for a bad spec, JobCancelled when
/// cancelled, std::runtime_error (message for the user) when the run fails (a diverged simulation
/// is a result, not a failure, where the kind reports it). Same spec → same result and artifacts
/// (bit-for-bit, except wall times, which are in the result's "timing" object only).
JobOutcome RunJob(const nlohmann::json& spec, const JobContext& ctx);

}  // namespace hexapod::jobs
