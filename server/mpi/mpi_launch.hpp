#pragma once
// The server's MPI launch (docs/cluster.md). With `hexapod serve --mpi-launch "mpirun -np 8"`,
// sweep jobs and evolve jobs with a task run as a child process
//   LAUNCH... [--hostfile FILE] HEXAPOD run SPEC.json --out JOB_DIR --workers N --progress-json
//             --stdin-cancel [--resume]
// instead of inside the server: the child's progress lines become the job's progress; cancelling
// writes "cancel" to its stdin, which the launcher forwards to rank 0 (it stops as on Ctrl-C, an
// evolution writing its checkpoint, which is kept), with SIGTERM and SIGKILL as fallbacks; and its
// result and artifacts are collected from the job's directory as an in-process job's are, plus the
// launch's output as the artifact mpi.log. No MPI here: this is only a launcher's command line and
// a child process.
//
// Threads: RunJobOnMpi runs on the job's thread and blocks it until the child has ended.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "server/jobs/job_runner.hpp"

namespace hexapod::mpi {

struct MpiLaunchConfig {
  /// The launcher and its options, split into words as a shell would (quotes, backslashes; no
  /// expansions): "mpirun --allow-run-as-root --oversubscribe -np 3", "srun -n 8".
  std::string launch;
  /// Optional: appended to the launcher's options as `--hostfile FILE`.
  std::filesystem::path hostfile;
  /// The hexapod executable every rank runs; empty: this process's own (/proc/self/exe).
  std::filesystem::path program;
};

/// Splits a command line into words: blanks separate, '…' and "…" group, \ escapes. Throws
/// std::invalid_argument for an unterminated quote.
std::vector<std::string> SplitCommandLine(std::string_view text);

/// Checks a configuration before the server starts: a launcher to run (found on PATH, or an
/// executable path), a readable host file. Throws std::invalid_argument naming the option
/// (--mpi-launch, --mpi-hostfile).
void ValidateMpiLaunch(const MpiLaunchConfig& config);

/// The child's command line for a spec file and a job's context.
std::vector<std::string> MpiLaunchCommand(const MpiLaunchConfig& config,
                                          const std::filesystem::path& spec_file,
                                          const jobs::JobContext& ctx);

/// Runs the job through the launch, with the same contract as jobs::RunJob: returns the result
/// and artifacts; throws JobCancelled once ctx.cancel was set (the child was terminated),
/// JobInputError when the child refused the spec, std::runtime_error naming what the launch
/// reported when it failed (a worker rank that died, a launcher that could not start). References
/// in the spec (evolve's init models) are resolved through ctx.resolve for the child, and the
/// result reports them as submitted.
jobs::JobOutcome RunJobOnMpi(const MpiLaunchConfig& config, const nlohmann::json& spec,
                             const jobs::JobContext& ctx);

}  // namespace hexapod::mpi
