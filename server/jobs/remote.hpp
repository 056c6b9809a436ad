#pragma once
// Batch items on other processes (docs/cluster.md). A RemoteBackend hands a job's items to worker
// processes — server/mpi implements it on MPI ranks — and this file names the kinds of items that
// can run there and how a worker rebuilds each kind's item function from its context, a JSON text
// every worker receives from rank 0: the robot evolution's candidates ("robot_trial") and the gain
// sweep's pairs ("gain_sweep"). No MPI here: the job kinds and the CLI only see this interface.

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "sim/experiments/evaluator.hpp"
#include "sim/experiments/limb_experiments.hpp"
#include "sim/experiments/robot_evolution.hpp"

namespace hexapod::jobs {

/// Item kinds: RobotTrialItem of a RobotEvolutionSpec, GainSweepItem of a GainSweepSpec.
inline constexpr std::string_view kRobotTrialItems = "robot_trial";
inline constexpr std::string_view kGainSweepItems = "gain_sweep";

/// Worker processes that evaluate batch items. Used by one thread (the one running the job).
class RemoteBackend {
 public:
  virtual ~RemoteBackend() = default;
  /// Processes that evaluate items; 0: none, the items run here on threads.
  virtual int Workers() const = 0;
  /// For messages: "2 MPI worker ranks".
  virtual std::string Describe() const = 0;
  /// An evaluator whose workers run RemoteItem(kind, context). Lives no longer than the backend.
  virtual std::unique_ptr<BatchEvaluator> Bind(std::string_view kind, std::string context) = 0;
  /// True once the launcher ended the run (a worker failed, or the run was cancelled): the
  /// evaluators stop at once, incomplete, so that the job can write its checkpoint.
  virtual bool Stopped() const = 0;
  /// Why it stopped, for the user, naming the failed worker when it can tell; empty until then.
  virtual std::string StopReason() const = 0;
};

/// Job specs whose batch items can run remotely: sweep, and evolve's robot branch ("task").
bool HasRemoteItems(const nlohmann::json& spec);

/// This process's backend: set by main when it is rank 0 of an MPI launch, null otherwise.
RemoteBackend* ActiveRemoteBackend();
void SetActiveRemoteBackend(RemoteBackend* backend);

/// The evaluator of a job's items: the backend's when it has workers (bound to `kind` and the
/// context `context()` returns), else a ThreadEvaluator on `workers` threads.
std::unique_ptr<BatchEvaluator> MakeEvaluator(RemoteBackend* backend, int workers,
                                              std::string_view kind,
                                              const std::function<std::string()>& context);

/// The context of each kind: everything its items depend on, numbers written to round trip.
std::string RobotTrialContext(const RobotEvolutionSpec& spec);
std::string GainSweepContext(const GainSweepSpec& spec);
/// The item function of `kind` rebuilt from its context, as a worker process builds it: the same
/// results bit for bit as the original's. Throws std::invalid_argument for an unknown kind or a
/// context that does not read.
ItemFn RemoteItem(std::string_view kind, const std::string& context);

}  // namespace hexapod::jobs
