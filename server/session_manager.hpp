#pragma once
// Every live session of the server: creation within limits, lookup with ownership checks,
// persistence of their configs (a restart brings them back paused at t = 0) and idle expiry.
//
// Threads: any thread may call any method; the map is under mutex_. Runners are shared so that
// a request holding one keeps it alive while another request deletes the session.

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/auth.hpp"
#include "server/session_runner.hpp"
#include "server/store.hpp"

namespace hexapod::server {

struct SessionLimits {
  int max_sessions = 50;                    ///< whole server
  int max_per_student = 3;                  ///< live sessions per student token
  int max_per_teacher = 20;                 ///< and per teacher
  std::chrono::seconds idle_timeout{1800};  ///< no watcher and no call for this long: deleted
};

class SessionManager {
 public:
  SessionManager(Store& store, SessionLimits limits);
  /// Stops the expiry thread and every runner (their configs stay in the store).
  ~SessionManager();

  /// Recreates the sessions stored by an earlier run, paused. Returns how many; a stored config
  /// this build rejects is logged by the caller through `failed` and removed from the store.
  int Restore(std::vector<std::string>& failed);

  /// Throws ApiError 429 when a limit is reached, api::CodecError for a bad config.
  std::shared_ptr<SessionRunner> Create(const Identity& who, const api::SessionConfig& config);
  /// Throws ApiError 404 for an unknown id or one the caller may not see.
  std::shared_ptr<SessionRunner> Get(const Identity& who, const std::string& id);
  std::vector<std::shared_ptr<SessionRunner>> List(const Identity& who);
  void Delete(const Identity& who, const std::string& id);
  int count() const;
  /// Stops every runner now (shutdown); their stored configs are kept for the next start.
  void CloseAll();

 private:
  void ExpireLoop();

  Store& store_;
  const SessionLimits limits_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::map<std::string, std::shared_ptr<SessionRunner>> sessions_;
  std::thread expiry_;
};

}  // namespace hexapod::server
