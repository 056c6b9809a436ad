#pragma once
// Batch jobs on a bounded worker pool: accept (validate, persist as queued), run (the same
// jobs::RunJob as `hexapod run`), report progress (store + WebSocket watchers), cancel, and
// survive restarts: a job that was running when the server stopped — gracefully or by kill -9 —
// is queued again and resumes from its checkpoint (evolve) or reruns from the start (every other
// kind is a pure function of its spec, so a rerun gives the same result). After kMaxAttempts
// interrupted starts it fails with that reason instead.
//
// Threads: workers own the jobs they run; everything else may be called from any thread and is
// guarded by mutex_.

#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "server/auth.hpp"
#include "server/jobs/job_runner.hpp"
#include "server/message_sink.hpp"
#include "server/model_library.hpp"
#include "server/store.hpp"
#include "sim/model/progress.hpp"

namespace hexapod::server {

struct JobLimits {
  int workers = 1;          ///< jobs running at once
  int job_threads = 1;      ///< threads each job may use
  int max_per_student = 2;  ///< queued + running jobs per student
  int max_per_teacher = 8;
  int max_attempts = 3;  ///< interrupted starts before a job fails
};

class JobManager {
 public:
  JobManager(Store& store, ModelLibrary& models, const Auth& auth, JobLimits limits);
  /// Stops like Shutdown().
  ~JobManager();

  /// How a job runs: jobs::RunJob by default; the server may hand some kinds elsewhere (an MPI
  /// launch, docs/cluster.md) with the same contract. Set before Start().
  using Runner =
      std::function<jobs::JobOutcome(const nlohmann::json& spec, const jobs::JobContext& ctx)>;
  void SetRunner(Runner runner) { runner_ = std::move(runner); }

  /// Requeues jobs a previous server left running (see the class comment) and starts the
  /// workers. Returns the number requeued.
  int Start();
  /// Cancels running jobs so that they checkpoint, leaves them queued for the next start, and
  /// joins the workers.
  void Shutdown();

  /// Validates and queues a spec; throws ApiError 400 (naming the field) or 429 (limit).
  JobRow Submit(const Identity& who, const nlohmann::json& spec);
  /// Throws ApiError 404 for unknown ids or other users' jobs.
  JobRow Get(const Identity& who, const std::string& id);
  std::vector<JobRow> List(const Identity& who);
  /// Queued: cancelled at once. Running: stops at its next check. Finished: ApiError 409.
  JobRow Cancel(const Identity& who, const std::string& id);
  /// A file the job wrote; throws ApiError 404 when there is no such artifact.
  std::filesystem::path ArtifactPath(const Identity& who, const std::string& id,
                                     const std::string& name, std::string& content_type);

  /// Progress events ({"type":"progress"...}, then {"type":"state"...} at the end) to the sink.
  void Watch(const std::string& id, const std::shared_ptr<MessageSink>& sink);
  void Unwatch(const std::string& id, const MessageSink* sink);

  int running() const;
  int queued() const;

  /// The API's Job document.
  nlohmann::json ToJson(const JobRow& row);

 private:
  using Watchers = std::vector<std::pair<const MessageSink*, std::weak_ptr<MessageSink>>>;
  void Work();
  void RunOne(JobRow row);
  void Broadcast(const std::string& id, const nlohmann::json& message);
  std::filesystem::path Resolve(const Identity& who, std::string_view ref, std::string_view what);

  Store& store_;
  ModelLibrary& models_;
  const Auth& auth_;
  const JobLimits limits_;
  Runner runner_ = jobs::RunJob;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  std::deque<std::string> queue_;                               ///< queued job ids, oldest first
  std::map<std::string, std::shared_ptr<CancelToken>> cancel_;  ///< running jobs
  std::map<std::string, Watchers> watchers_;
  std::map<std::string, JobRow> rows_;  ///< every job, the store's rows kept in memory
  int running_ = 0;
  std::vector<std::thread> workers_;
};

}  // namespace hexapod::server
