#pragma once
// What every job kind needs besides its own experiment: the spec with its schema's defaults, input
// errors naming the field, references, joint controllers from JSON, and JobRun (artifacts,
// throttled progress, cancellation, warnings). Internal to server/jobs and its MPI launch
// (server/mpi/mpi_launch.cpp), which collects a job's files as the in-process runners do.

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/jobs/job_runner.hpp"
#include "sim/control/controller_set.hpp"

namespace hexapod::jobs {

using Resolver = std::function<std::filesystem::path(std::string_view, std::string_view)>;

/// `spec` with the "default" of every property its schema declares and the spec leaves out
/// (following "$ref"s to find a default). `schema` names an embedded schema (job_sweep), `pointer`
/// the object schema inside it (for a oneOf branch: "/definitions/rastrigin"). The schema is the
/// one place a job's defaults are written down; runners read every field with at().
nlohmann::json WithDefaults(const nlohmann::json& spec, std::string_view schema,
                            std::string_view pointer = "");

/// Runs `f`, turning a std::invalid_argument it throws into JobInputError "FIELD: message" (just
/// the message for an empty field: one that names its field already).
template <typename F>
auto InputCheck(const std::string& field, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const JobInputError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw JobInputError(field.empty() ? std::string(e.what()) : field + ": " + e.what());
  }
}

/// The file a reference names: through `resolve` when given, else the reference itself is the
/// path. Throws JobInputError naming `field` when it cannot be resolved or does not exist.
std::filesystem::path ResolveReference(const Resolver& resolve, const std::string& ref,
                                       std::string_view what, const std::string& field);

/// A whole file's bytes (a job's result.json or summary.json, a launch's log). Throws
/// std::runtime_error "cannot read PATH".
std::string ReadFile(const std::filesystem::path& path);

/// The flat joint indices of a joint_selector.json value: "leg1.hip1", "leg1" or "leg1.*",
/// "hip1" | "hip2" | "knee" (on every leg), "all". Throws std::invalid_argument.
std::vector<int> SelectJoints(std::string_view selector);

/// One joint_controller entry of a spec, its controller built (a PID, or an LCNN model loaded).
struct JointChoice {
  std::vector<int> joints;
  std::unique_ptr<JointController> controller;  ///< cloned for every selected joint
  std::string text;  ///< as the CLI's --joint would read: "leg1.hip1=pid:18,27,0.3"
};
/// Reads a "joints"/"drive" array (job_common.json#/definitions/joint_controller), resolving
/// and loading every model (`load_models` false: the models are left alone and their entries get
/// no controller). Throws JobInputError naming the entry ("joints/1/model: ...").
std::vector<JointChoice> JointChoicesFromJson(const nlohmann::json& list, const std::string& field,
                                              const Resolver& resolve, bool load_models = true);
/// Queues every choice on `set`, in order (later entries override earlier ones).
void ApplyJointChoices(const std::vector<JointChoice>& choices, ControllerSet& set);
/// The choices' CLI texts, for run records.
std::vector<std::string> JointChoiceTexts(const std::vector<JointChoice>& choices);

/// One running job: where its files go and what it reports. Owned by the job's thread.
class JobRun {
 public:
  explicit JobRun(const JobContext& ctx);

  const JobContext& ctx() const { return ctx_; }
  int workers() const { return ctx_.workers < 1 ? 1 : ctx_.workers; }
  /// The path of artifact `name` in the output directory.
  std::string Path(std::string_view name) const;
  /// Records a file already written into the output directory.
  void AddArtifact(std::string name, std::string content_type, std::string role);
  /// Writes `content` as NAME.partial, renames it to NAME and records it.
  void WriteArtifact(const std::string& name, const std::string& content_type,
                     const std::string& role, const std::string& content);
  /// Draws a PNG artifact with `draw(path)`. A picture that cannot be drawn (no gnuplot) is a
  /// warning in the result, not a failure: the job's numbers are all there.
  void DrawPicture(const std::string& name, const std::function<void(const std::string&)>& draw);

  /// Progress 0..1 to ctx.progress, at most every 100 ms (the first and fraction 1 always).
  void Progress(double fraction, std::string_view message);
  bool Cancelled() const { return ctx_.cancel != nullptr && ctx_.cancel->load(); }
  /// Throws JobCancelled once ctx.cancel is set.
  void CheckCancel() const;

  void Warn(std::string message) { warnings_.push_back(std::move(message)); }
  const std::vector<std::string>& warnings() const { return warnings_; }
  const std::vector<Artifact>& artifacts() const { return artifacts_; }

 private:
  const JobContext& ctx_;
  std::vector<Artifact> artifacts_;
  std::vector<std::string> warnings_;
  bool reported_ = false;
  std::chrono::steady_clock::time_point last_report_;
};

/// The progress callback of a sim runner (done of total items) as job progress, with `unit`
/// in the message ("12/40 pairs").
ProgressFn CountProgress(JobRun& run, std::string unit);

}  // namespace hexapod::jobs
