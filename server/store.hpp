#pragma once
// The server's persistent state: one SQLite database (WAL) in the data directory, plus artifact
// and model files under it. Every write is one transaction, so a kill -9 leaves either the old or
// the new row, never half of one.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

struct sqlite3;

namespace hexapod::server {

/// Milliseconds since the Unix epoch (what the store keeps for every time stamp).
std::int64_t NowMs();
/// RFC 3339 in UTC with milliseconds: "2026-12-13T07:36:36.123Z".
std::string FormatTime(std::int64_t ms);

struct SessionRow {
  std::string id;
  std::string owner;
  std::string name;
  std::string config_json;  ///< the session config with defaults filled in
  std::int64_t created_ms = 0;
};

struct JobRow {
  std::string id;
  std::string owner;
  std::string kind;
  std::string spec_json;
  std::string state = "queued";  ///< queued | running | succeeded | failed | cancelled
  double progress = 0.0;
  std::string message;
  std::optional<std::string> error;
  std::optional<std::string> result_json;
  std::string artifacts_json = "[]";  ///< [{name, content_type, role, bytes}]
  std::int64_t created_ms = 0;
  std::optional<std::int64_t> started_ms;
  std::optional<std::int64_t> finished_ms;
  int attempts = 0;  ///< times a worker started it (restarts after a server stop count)
};

struct ModelRow {
  std::string id;
  std::string owner;
  std::string name;
  std::string joint;
  int inputs = 0;
  int clusters = 0;
  std::string source;  ///< "upload" or "job:ID"
  std::string sha256;
  std::int64_t bytes = 0;
  std::int64_t created_ms = 0;
};

/// Thread-safe: one connection behind a mutex (the server's writes are small and rare compared
/// with simulation work, so serialising them costs nothing measurable).
class Store {
 public:
  /// Opens or creates DATA_DIR/hexapod.db (and DATA_DIR/jobs, DATA_DIR/models), migrating the
  /// schema. Throws std::runtime_error naming the file when it cannot be opened or is not a
  /// Hexapod Lab database.
  explicit Store(const std::filesystem::path& data_dir);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  const std::filesystem::path& data_dir() const { return data_dir_; }
  std::filesystem::path JobDir(const std::string& job_id) const;
  std::filesystem::path ModelFile(const std::string& model_id) const;

  void PutSession(const SessionRow& row);  ///< insert or replace
  void DeleteSession(const std::string& id);
  std::vector<SessionRow> Sessions();

  void InsertJob(const JobRow& row);
  /// Writes every mutable column of the job (state, progress, message, error, result,
  /// artifacts, times, attempts).
  void UpdateJob(const JobRow& row);
  std::optional<JobRow> Job(const std::string& id);
  /// All jobs, oldest first.
  std::vector<JobRow> Jobs();

  void InsertModel(const ModelRow& row);
  void DeleteModel(const std::string& id);
  std::optional<ModelRow> Model(const std::string& id);
  std::vector<ModelRow> Models();

  /// A new random identifier: 16 lowercase hex digits.
  static std::string NewId();

 private:
  void Exec(const char* sql);
  void Migrate();

  std::filesystem::path data_dir_;
  std::mutex mutex_;
  sqlite3* db_ = nullptr;
};

}  // namespace hexapod::server
