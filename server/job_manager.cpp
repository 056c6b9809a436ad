#include "server/job_manager.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

#include "api/schema.hpp"
#include "server/http_util.hpp"
#include "server/jobs/job_runner.hpp"

namespace hexapod::server {

using nlohmann::json;

namespace {
bool Finished(const std::string& state) {
  return state == "succeeded" || state == "failed" || state == "cancelled";
}
// Progress is written to the store at most this often (watchers get every update).
constexpr std::int64_t kSaveEveryMs = 1000;
}  // namespace

JobManager::JobManager(Store& store, ModelLibrary& models, const Auth& auth, JobLimits limits)
    : store_(store), models_(models), auth_(auth), limits_(limits) {}

JobManager::~JobManager() { Shutdown(); }

int JobManager::Start() {
  int requeued = 0;
  for (auto& row : store_.Jobs()) {
    if (row.state == "running") {
      if (row.attempts >= limits_.max_attempts) {
        row.state = "failed";
        row.error = "the server stopped while this job was running, " +
                    std::to_string(row.attempts) + " times; not retrying";
        row.finished_ms = NowMs();
      } else {
        row.state = "queued";
        row.message = "requeued: the server stopped while it was running";
        ++requeued;
      }
      store_.UpdateJob(row);
    }
    std::lock_guard lock(mutex_);
    if (row.state == "queued") queue_.push_back(row.id);
    rows_[row.id] = std::move(row);
  }
  std::lock_guard lock(mutex_);
  stopping_ = false;
  for (int i = 0; i < std::max(1, limits_.workers); ++i) workers_.emplace_back([this] { Work(); });
  return requeued;
}

void JobManager::Shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (workers_.empty()) return;
    stopping_ = true;
    for (auto& [id, token] : cancel_) token->store(true);
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
  workers_.clear();
}

json JobManager::ToJson(const JobRow& r) {
  json j = {{"id", r.id},
            {"owner", r.owner},
            {"kind", r.kind},
            {"spec", json::parse(r.spec_json, nullptr, false)},
            {"state", r.state},
            {"progress", r.progress},
            {"message", r.message},
            {"created_at", FormatTime(r.created_ms)},
            {"started_at", r.started_ms ? json(FormatTime(*r.started_ms)) : json(nullptr)},
            {"finished_at", r.finished_ms ? json(FormatTime(*r.finished_ms)) : json(nullptr)},
            {"error", r.error ? json(*r.error) : json(nullptr)},
            {"artifacts", json::parse(r.artifacts_json, nullptr, false)}};
  json models = json::array();
  for (const auto& m : models_.FromSource("job:" + r.id)) models.push_back(m.id);
  j["models"] = models;
  return j;
}

std::filesystem::path JobManager::Resolve(const Identity& who, std::string_view ref,
                                          std::string_view what) {
  // Server jobs read only what the API can name: another job's artifact or a stored model.
  const std::string text(ref);
  if (text.rfind("model:", 0) == 0) {
    try {
      return models_.File(models_.Get(who, text.substr(6)));
    } catch (const ApiError&) {
      throw jobs::JobInputError(std::string(what) + ": no model '" + text.substr(6) + "'");
    }
  }
  if (text.rfind("job:", 0) == 0) {
    const auto slash = text.find('/', 4);
    if (slash != std::string::npos) {
      const std::string id = text.substr(4, slash - 4), name = text.substr(slash + 1);
      std::string type;
      try {
        return ArtifactPath(who, id, name, type);
      } catch (const ApiError&) {
      }
    }
    throw jobs::JobInputError(std::string(what) + ": no artifact '" + text +
                              "' (expected job:JOB_ID/ARTIFACT_NAME of a finished job of yours)");
  }
  throw jobs::JobInputError(std::string(what) + ": '" + text +
                            "' is not a server reference (use job:JOB_ID/ARTIFACT or model:ID)");
}

JobRow JobManager::Submit(const Identity& who, const json& spec) {
  try {
    jobs::ValidateJobSpec(spec, [this, who](std::string_view ref, std::string_view what) {
      return Resolve(who, ref, what);
    });
  } catch (const api::SchemaError& e) {
    throw SchemaFailure(e);
  } catch (const std::invalid_argument& e) {
    throw Invalid(e.what());
  }
  JobRow row;
  row.id = Store::NewId();
  row.owner = who.name;
  row.kind = spec.at("kind").get<std::string>();
  row.spec_json = spec.dump();
  row.created_ms = NowMs();
  row.message = "queued";
  std::unique_lock lock(mutex_);
  int own = 0;
  for (const auto& [id, r] : rows_) own += r.owner == who.name && !Finished(r.state);
  const int cap = who.teacher() ? limits_.max_per_teacher : limits_.max_per_student;
  if (own >= cap) {
    throw ApiError(http::status::too_many_requests, "too_many_requests",
                   who.name + " already has " + std::to_string(own) +
                       " unfinished jobs (the limit); wait for one or cancel it",
                   {{"limit", cap}});
  }
  store_.InsertJob(row);
  rows_[row.id] = row;
  queue_.push_back(row.id);
  lock.unlock();
  wake_.notify_one();
  return row;
}

JobRow JobManager::Get(const Identity& who, const std::string& id) {
  std::lock_guard lock(mutex_);
  const auto it = rows_.find(id);
  if (it == rows_.end() || !who.Owns(it->second.owner)) throw NotFound("job " + id);
  return it->second;
}

std::vector<JobRow> JobManager::List(const Identity& who) {
  std::vector<JobRow> out;
  std::lock_guard lock(mutex_);
  for (const auto& [id, r] : rows_) {
    if (who.Owns(r.owner)) out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const JobRow& a, const JobRow& b) {
    return a.created_ms != b.created_ms ? a.created_ms > b.created_ms
                                        : a.id > b.id;  // newest first
  });
  return out;
}

JobRow JobManager::Cancel(const Identity& who, const std::string& id) {
  std::unique_lock lock(mutex_);
  const auto it = rows_.find(id);
  if (it == rows_.end() || !who.Owns(it->second.owner)) throw NotFound("job " + id);
  JobRow& row = it->second;
  if (Finished(row.state)) {
    throw ApiError(http::status::conflict, "conflict",
                   "job " + id + " already " + row.state + "; nothing to cancel");
  }
  if (row.state == "queued") {
    std::erase(queue_, id);
    row.state = "cancelled";
    row.message = "cancelled before it started";
    row.finished_ms = NowMs();
    store_.UpdateJob(row);
    const JobRow copy = row;
    lock.unlock();
    Broadcast(id, {{"type", "state"}, {"job", ToJson(copy)}});
    return copy;
  }
  if (auto c = cancel_.find(id); c != cancel_.end()) c->second->store(true);
  row.message = "cancelling";
  return row;
}

std::filesystem::path JobManager::ArtifactPath(const Identity& who, const std::string& id,
                                               const std::string& name, std::string& content_type) {
  const JobRow row = Get(who, id);
  const json artifacts = json::parse(row.artifacts_json, nullptr, false);
  if (artifacts.is_array()) {
    for (const auto& a : artifacts) {
      // Only names the job listed: a request can never reach outside the job's directory.
      if (a.value("name", "") == name) {
        content_type = a.value("content_type", "application/octet-stream");
        return store_.JobDir(id) / name;
      }
    }
  }
  throw NotFound("artifact '" + name + "' of job " + id);
}

void JobManager::Watch(const std::string& id, const std::shared_ptr<MessageSink>& sink) {
  std::lock_guard lock(mutex_);
  watchers_[id].emplace_back(sink.get(), sink);
}

void JobManager::Unwatch(const std::string& id, const MessageSink* sink) {
  std::lock_guard lock(mutex_);
  auto it = watchers_.find(id);
  if (it == watchers_.end()) return;
  std::erase_if(it->second, [sink](const auto& w) { return w.first == sink; });
  if (it->second.empty()) watchers_.erase(it);
}

void JobManager::Broadcast(const std::string& id, const json& message) {
  std::vector<std::shared_ptr<MessageSink>> sinks;
  {
    std::lock_guard lock(mutex_);
    if (auto it = watchers_.find(id); it != watchers_.end()) {
      for (const auto& [key, weak] : it->second) {
        if (auto s = weak.lock()) sinks.push_back(std::move(s));
      }
    }
  }
  if (sinks.empty()) return;
  auto text = std::make_shared<const std::string>(message.dump());
  const bool final = message.value("type", "") == "state";
  for (const auto& s : sinks) {
    s->Send(text, !final);  // progress may be dropped for a slow watcher; the end never is
    if (final) s->CloseSink("job finished", /*normal=*/true);
  }
}

int JobManager::running() const {
  std::lock_guard lock(mutex_);
  return running_;
}

int JobManager::queued() const {
  std::lock_guard lock(mutex_);
  return static_cast<int>(queue_.size());
}

void JobManager::Work() {
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    const std::string id = queue_.front();
    queue_.pop_front();
    JobRow& row = rows_.at(id);
    row.state = "running";
    row.started_ms = NowMs();
    row.attempts += 1;
    row.message = "started";
    row.error.reset();
    store_.UpdateJob(row);
    const JobRow copy = row;
    ++running_;
    lock.unlock();
    RunOne(copy);
    lock.lock();
    --running_;
  }
}

void JobManager::RunOne(JobRow row) {
  auto cancel = std::make_shared<CancelToken>(false);
  {
    std::lock_guard lock(mutex_);
    cancel_[row.id] = cancel;
  }
  const Identity owner{row.owner, auth_.IsTeacher(row.owner) ? Role::kTeacher : Role::kStudent};
  const auto dir = store_.JobDir(row.id);
  std::filesystem::create_directories(dir);
  spdlog::info("event=job_started job={} kind={} owner={} attempt={}", row.id, row.kind, row.owner,
               row.attempts);

  jobs::JobContext ctx;
  ctx.out_dir = dir;
  ctx.workers = std::max(1, limits_.job_threads);
  ctx.cancel = cancel.get();
  ctx.resume = row.attempts > 1;  // a restart continues from the checkpoint, if any
  ctx.resolve = [this, owner](std::string_view ref, std::string_view what) {
    return Resolve(owner, ref, what);
  };
  std::int64_t last_saved = 0;
  ctx.progress = [&](double fraction, std::string_view message) {
    const std::int64_t now = NowMs();
    {
      std::lock_guard lock(mutex_);
      JobRow& r = rows_.at(row.id);
      r.progress = std::clamp(fraction, 0.0, 1.0);
      r.message = std::string(message);
      if (now - last_saved >= kSaveEveryMs) {
        store_.UpdateJob(r);
        last_saved = now;
      }
    }
    Broadcast(row.id, {{"type", "progress"},
                       {"progress", std::clamp(fraction, 0.0, 1.0)},
                       {"message", message},
                       {"state", "running"}});
  };

  std::string state = "succeeded", message = "done";
  std::optional<std::string> error, result;
  json artifacts = json::array();
  bool interrupted = false;
  try {
    const json spec = json::parse(row.spec_json);
    jobs::JobOutcome outcome = runner_(spec, ctx);
    result = outcome.result.dump();
    for (const auto& a : outcome.artifacts) {
      std::error_code ec;
      const auto bytes = std::filesystem::file_size(dir / a.name, ec);
      artifacts.push_back({{"name", a.name},
                           {"content_type", a.content_type},
                           {"role", a.role},
                           {"bytes", ec ? 0 : static_cast<std::int64_t>(bytes)}});
      if (a.role == "model") {
        try {
          models_.AddFile(row.owner, dir / a.name, "job:" + row.id);
        } catch (const std::exception& e) {
          spdlog::warn("event=job_model_rejected job={} artifact={} error=\"{}\"", row.id, a.name,
                       e.what());
        }
      }
    }
  } catch (const jobs::JobCancelled&) {
    std::lock_guard lock(mutex_);
    if (stopping_) {
      interrupted = true;  // server shutdown, not the user: run again at the next start
    } else {
      state = "cancelled";
      message = "cancelled";
    }
  } catch (const std::exception& e) {
    state = "failed";
    message = "failed";
    error = e.what();
  }

  std::unique_lock lock(mutex_);
  cancel_.erase(row.id);
  JobRow& r = rows_.at(row.id);
  if (interrupted) {
    // Left "running" in the store on purpose: Start() requeues it with resume.
    r.message = "interrupted by a server stop; resumes at the next start";
    store_.UpdateJob(r);
    spdlog::info("event=job_interrupted job={}", row.id);
    return;
  }
  r.state = state;
  r.message = message;
  r.error = error;
  r.result_json = result;
  r.artifacts_json = artifacts.dump();
  r.finished_ms = NowMs();
  if (state == "succeeded") r.progress = 1.0;
  store_.UpdateJob(r);
  const JobRow copy = r;
  lock.unlock();
  spdlog::info("event=job_finished job={} state={} seconds={:.2f}{}", copy.id, copy.state,
               static_cast<double>(*copy.finished_ms - *copy.started_ms) / 1000.0,
               copy.error ? " error=\"" + *copy.error + "\"" : std::string());
  Broadcast(copy.id, {{"type", "state"}, {"job", ToJson(copy)}});
}

}  // namespace hexapod::server
