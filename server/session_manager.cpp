#include "server/session_manager.hpp"

#include <spdlog/spdlog.h>

#include "server/http_util.hpp"

namespace hexapod::server {

SessionManager::SessionManager(Store& store, SessionLimits limits)
    : store_(store), limits_(limits), expiry_([this] { ExpireLoop(); }) {}

SessionManager::~SessionManager() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  expiry_.join();
  CloseAll();
}

int SessionManager::Restore(std::vector<std::string>& failed) {
  int restored = 0;
  for (const auto& row : store_.Sessions()) {
    try {
      auto config = api::SessionConfigFromJson(nlohmann::json::parse(row.config_json));
      config.paused = true;  // nobody is watching yet: wait for a play
      auto runner =
          std::make_shared<SessionRunner>(row.id, row.owner, row.name, config, row.created_ms);
      std::lock_guard lock(mutex_);
      sessions_[row.id] = std::move(runner);
      ++restored;
    } catch (const std::exception& e) {
      failed.push_back(row.id + ": " + e.what());
      store_.DeleteSession(row.id);
    }
  }
  return restored;
}

std::shared_ptr<SessionRunner> SessionManager::Create(const Identity& who,
                                                      const api::SessionConfig& config) {
  {
    std::lock_guard lock(mutex_);
    if (static_cast<int>(sessions_.size()) >= limits_.max_sessions) {
      throw ApiError(http::status::too_many_requests, "too_many_requests",
                     "the server runs its maximum of " + std::to_string(limits_.max_sessions) +
                         " sessions; delete one first");
    }
    int own = 0;
    for (const auto& [id, s] : sessions_) own += s->owner() == who.name;
    const int cap = who.teacher() ? limits_.max_per_teacher : limits_.max_per_student;
    if (own >= cap) {
      throw ApiError(http::status::too_many_requests, "too_many_requests",
                     who.name + " already has " + std::to_string(own) +
                         " live sessions (the limit); delete one first",
                     {{"limit", cap}});
    }
  }
  const std::string id = Store::NewId();
  const std::int64_t now = NowMs();
  const std::string name = config.name.empty() ? id : config.name;
  auto runner = std::make_shared<SessionRunner>(id, who.name, name, config, now);
  store_.PutSession({id, who.name, name, api::ToJson(config).dump(), now});
  std::lock_guard lock(mutex_);
  sessions_[id] = runner;
  return runner;
}

std::shared_ptr<SessionRunner> SessionManager::Get(const Identity& who, const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = sessions_.find(id);
  // Someone else's session is "not found": a student learns nothing about others' ids.
  if (it == sessions_.end() || !who.Owns(it->second->owner())) throw NotFound("session " + id);
  it->second->Touch();
  return it->second;
}

std::vector<std::shared_ptr<SessionRunner>> SessionManager::List(const Identity& who) {
  std::vector<std::shared_ptr<SessionRunner>> out;
  std::lock_guard lock(mutex_);
  for (const auto& [id, s] : sessions_) {
    if (who.Owns(s->owner())) out.push_back(s);
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a->created_ms() < b->created_ms(); });
  return out;
}

void SessionManager::Delete(const Identity& who, const std::string& id) {
  std::shared_ptr<SessionRunner> runner;
  {
    std::lock_guard lock(mutex_);
    const auto it = sessions_.find(id);
    if (it == sessions_.end() || !who.Owns(it->second->owner())) throw NotFound("session " + id);
    runner = std::move(it->second);
    sessions_.erase(it);
  }
  runner->Close("deleted", who.name);
  store_.DeleteSession(id);
  // The runner stops when the last holder (maybe a request in flight) lets go.
}

int SessionManager::count() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(sessions_.size());
}

void SessionManager::CloseAll() {
  std::map<std::string, std::shared_ptr<SessionRunner>> closing;
  {
    std::lock_guard lock(mutex_);
    closing.swap(sessions_);
  }
  closing.clear();  // joins each runner's thread
}

void SessionManager::ExpireLoop() {
  std::unique_lock lock(mutex_);
  while (!stop_) {
    wake_.wait_for(lock, std::chrono::seconds(5));
    if (stop_) break;
    const auto cutoff =
        NowMs() -
        std::chrono::duration_cast<std::chrono::milliseconds>(limits_.idle_timeout).count();
    std::vector<std::shared_ptr<SessionRunner>> expired;
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      if (it->second->last_active_ms() < cutoff) {
        expired.push_back(std::move(it->second));
        it = sessions_.erase(it);
      } else {
        ++it;
      }
    }
    lock.unlock();
    for (const auto& s : expired) {
      spdlog::info("event=session_expired session={} owner={}", s->id(), s->owner());
      s->Close("expired");
      store_.DeleteSession(s->id());
    }
    expired.clear();
    lock.lock();
  }
}

}  // namespace hexapod::server
