#include "server/store.hpp"

#include <sqlite3.h>

#include <chrono>
#include <ctime>
#include <random>
#include <stdexcept>

namespace hexapod::server {
namespace {

constexpr int kSchemaVersion = 1;
// Written into the database so `hexapod serve` refuses a file that is some other program's.
constexpr int kApplicationId = 0x48455841;  // "HEXA"

// One prepared statement; binds by position (1-based), steps, reads columns by position.
class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK) Fail("prepare");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, const std::string& v) {
    Check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& Bind(int i, std::int64_t v) {
    Check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& Bind(int i, double v) {
    Check(sqlite3_bind_double(stmt_, i, v));
    return *this;
  }
  template <typename T>
  Statement& Bind(int i, const std::optional<T>& v) {
    if (v) return Bind(i, *v);
    Check(sqlite3_bind_null(stmt_, i));
    return *this;
  }
  /// Binds the values to parameters 1, 2, … in order.
  template <typename... T>
  Statement& BindAll(const T&... values) {
    int i = 0;
    (Bind(++i, values), ...);
    return *this;
  }
  /// True while rows come; false when done.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    Fail("step");
  }
  void Run() { Step(); }

  std::string Text(int col) const {
    const auto* p = sqlite3_column_text(stmt_, col);
    return p ? std::string(reinterpret_cast<const char*>(p),
                           static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
             : std::string();
  }
  std::optional<std::string> OptText(int col) const {
    if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
    return Text(col);
  }
  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  std::optional<std::int64_t> OptInt(int col) const {
    if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
    return Int(col);
  }
  double Real(int col) const { return sqlite3_column_double(stmt_, col); }

 private:
  void Check(int rc) {
    if (rc != SQLITE_OK) Fail("bind");
  }
  [[noreturn]] void Fail(const char* what) {
    throw std::runtime_error(std::string("database ") + what + ": " + sqlite3_errmsg(db_));
  }
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kJobColumns =
    "id, owner, kind, spec, state, progress, message, error, result, artifacts, created_ms, "
    "started_ms, finished_ms, attempts";

JobRow ReadJob(const Statement& s) {
  JobRow r;
  r.id = s.Text(0);
  r.owner = s.Text(1);
  r.kind = s.Text(2);
  r.spec_json = s.Text(3);
  r.state = s.Text(4);
  r.progress = s.Real(5);
  r.message = s.Text(6);
  r.error = s.OptText(7);
  r.result_json = s.OptText(8);
  r.artifacts_json = s.Text(9);
  r.created_ms = s.Int(10);
  r.started_ms = s.OptInt(11);
  r.finished_ms = s.OptInt(12);
  r.attempts = static_cast<int>(s.Int(13));
  return r;
}

constexpr const char* kModelColumns =
    "id, owner, name, joint, inputs, clusters, source, sha256, bytes, created_ms";

ModelRow ReadModel(const Statement& s) {
  ModelRow r;
  r.id = s.Text(0);
  r.owner = s.Text(1);
  r.name = s.Text(2);
  r.joint = s.Text(3);
  r.inputs = static_cast<int>(s.Int(4));
  r.clusters = static_cast<int>(s.Int(5));
  r.source = s.Text(6);
  r.sha256 = s.Text(7);
  r.bytes = s.Int(8);
  r.created_ms = s.Int(9);
  return r;
}

}  // namespace

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string FormatTime(std::int64_t ms) {
  const std::time_t secs = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[40];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  char frac[8];
  std::snprintf(frac, sizeof frac, ".%03dZ", static_cast<int>(ms % 1000));
  return std::string(buf, n) + frac;
}

Store::Store(const std::filesystem::path& data_dir) : data_dir_(data_dir) {
  std::filesystem::create_directories(data_dir_ / "jobs");
  std::filesystem::create_directories(data_dir_ / "models");
  const auto file = data_dir_ / "hexapod.db";
  if (sqlite3_open_v2(file.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw std::runtime_error("cannot open the database " + file.string() + ": " + why);
  }
  sqlite3_busy_timeout(db_, 5000);
  try {
    // WAL: readers never block the writer and a crash mid-write loses nothing committed.
    Exec("PRAGMA journal_mode=WAL");
    Exec("PRAGMA synchronous=NORMAL");
    Exec("PRAGMA foreign_keys=ON");
    Migrate();
  } catch (const std::exception& e) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error(file.string() + ": " + e.what());
  }
}

Store::~Store() { sqlite3_close(db_); }

void Store::Exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string why = err ? err : sqlite3_errmsg(db_);
    sqlite3_free(err);
    throw std::runtime_error(why);
  }
}

void Store::Migrate() {
  Statement app(db_, "PRAGMA application_id");
  app.Step();
  const auto app_id = app.Int(0);
  Statement ver(db_, "PRAGMA user_version");
  ver.Step();
  const auto version = ver.Int(0);
  if (app_id != 0 && app_id != kApplicationId) {
    throw std::runtime_error("not a Hexapod Lab database (application_id " +
                             std::to_string(app_id) + ")");
  }
  if (version > kSchemaVersion) {
    throw std::runtime_error("the database is schema version " + std::to_string(version) +
                             ", newer than this build (" + std::to_string(kSchemaVersion) +
                             "): upgrade hexapod");
  }
  if (version == kSchemaVersion) return;
  Exec("BEGIN IMMEDIATE");
  try {
    Exec(R"sql(
      CREATE TABLE IF NOT EXISTS sessions (
        id TEXT PRIMARY KEY, owner TEXT NOT NULL, name TEXT NOT NULL, config TEXT NOT NULL,
        created_ms INTEGER NOT NULL);
      CREATE TABLE IF NOT EXISTS jobs (
        id TEXT PRIMARY KEY, owner TEXT NOT NULL, kind TEXT NOT NULL, spec TEXT NOT NULL,
        state TEXT NOT NULL, progress REAL NOT NULL, message TEXT NOT NULL, error TEXT,
        result TEXT, artifacts TEXT NOT NULL, created_ms INTEGER NOT NULL, started_ms INTEGER,
        finished_ms INTEGER, attempts INTEGER NOT NULL);
      CREATE INDEX IF NOT EXISTS jobs_by_state ON jobs(state, created_ms);
      CREATE TABLE IF NOT EXISTS models (
        id TEXT PRIMARY KEY, owner TEXT NOT NULL, name TEXT NOT NULL, joint TEXT NOT NULL,
        inputs INTEGER NOT NULL, clusters INTEGER NOT NULL, source TEXT NOT NULL,
        sha256 TEXT NOT NULL, bytes INTEGER NOT NULL, created_ms INTEGER NOT NULL);
    )sql");
    Exec(("PRAGMA application_id=" + std::to_string(kApplicationId)).c_str());
    Exec(("PRAGMA user_version=" + std::to_string(kSchemaVersion)).c_str());
    Exec("COMMIT");
  } catch (...) {
    Exec("ROLLBACK");
    throw;
  }
}

std::filesystem::path Store::JobDir(const std::string& job_id) const {
  return data_dir_ / "jobs" / job_id;
}
std::filesystem::path Store::ModelFile(const std::string& model_id) const {
  return data_dir_ / "models" / (model_id + ".json");
}

void Store::PutSession(const SessionRow& row) {
  std::lock_guard lock(mutex_);
  Statement(db_,
            "INSERT OR REPLACE INTO sessions (id, owner, name, config, created_ms) "
            "VALUES (?, ?, ?, ?, ?)")
      .BindAll(row.id, row.owner, row.name, row.config_json, row.created_ms)
      .Run();
}

void Store::DeleteSession(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement(db_, "DELETE FROM sessions WHERE id = ?").Bind(1, id).Run();
}

std::vector<SessionRow> Store::Sessions() {
  std::lock_guard lock(mutex_);
  Statement s(db_,
              "SELECT id, owner, name, config, created_ms FROM sessions ORDER BY created_ms, id");
  std::vector<SessionRow> rows;
  while (s.Step()) rows.push_back({s.Text(0), s.Text(1), s.Text(2), s.Text(3), s.Int(4)});
  return rows;
}

void Store::InsertJob(const JobRow& r) {
  std::lock_guard lock(mutex_);
  Statement(db_, (std::string("INSERT INTO jobs (") + kJobColumns +
                  ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
                     .c_str())
      .BindAll(r.id, r.owner, r.kind, r.spec_json, r.state, r.progress, r.message, r.error,
               r.result_json, r.artifacts_json, r.created_ms, r.started_ms, r.finished_ms,
               static_cast<std::int64_t>(r.attempts))
      .Run();
}

void Store::UpdateJob(const JobRow& r) {
  std::lock_guard lock(mutex_);
  Statement(db_,
            "UPDATE jobs SET state = ?, progress = ?, message = ?, error = ?, result = ?, "
            "artifacts = ?, started_ms = ?, finished_ms = ?, attempts = ? WHERE id = ?")
      .BindAll(r.state, r.progress, r.message, r.error, r.result_json, r.artifacts_json,
               r.started_ms, r.finished_ms, static_cast<std::int64_t>(r.attempts), r.id)
      .Run();
}

std::optional<JobRow> Store::Job(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kJobColumns + " FROM jobs WHERE id = ?").c_str());
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadJob(s);
}

std::vector<JobRow> Store::Jobs() {
  std::lock_guard lock(mutex_);
  Statement s(
      db_, (std::string("SELECT ") + kJobColumns + " FROM jobs ORDER BY created_ms, id").c_str());
  std::vector<JobRow> rows;
  while (s.Step()) rows.push_back(ReadJob(s));
  return rows;
}

void Store::InsertModel(const ModelRow& r) {
  std::lock_guard lock(mutex_);
  Statement(db_, (std::string("INSERT INTO models (") + kModelColumns +
                  ") VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)")
                     .c_str())
      .BindAll(r.id, r.owner, r.name, r.joint, static_cast<std::int64_t>(r.inputs),
               static_cast<std::int64_t>(r.clusters), r.source, r.sha256, r.bytes, r.created_ms)
      .Run();
}

void Store::DeleteModel(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement(db_, "DELETE FROM models WHERE id = ?").Bind(1, id).Run();
}

std::optional<ModelRow> Store::Model(const std::string& id) {
  std::lock_guard lock(mutex_);
  Statement s(db_, (std::string("SELECT ") + kModelColumns + " FROM models WHERE id = ?").c_str());
  s.Bind(1, id);
  if (!s.Step()) return std::nullopt;
  return ReadModel(s);
}

std::vector<ModelRow> Store::Models() {
  std::lock_guard lock(mutex_);
  Statement s(
      db_,
      (std::string("SELECT ") + kModelColumns + " FROM models ORDER BY created_ms, id").c_str());
  std::vector<ModelRow> rows;
  while (s.Step()) rows.push_back(ReadModel(s));
  return rows;
}

std::string Store::NewId() {
  // Not a secret (tokens are), only unique: 64 random bits from the OS.
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng()));
  return buf;
}

}  // namespace hexapod::server
