#include "server/mpi/mpi_launch.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "server/jobs/job_support.hpp"

namespace hexapod::mpi {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kSpecFile = ".mpi-spec.json";  // hidden: never listed as an artifact
constexpr const char* kLogFile = "mpi.log";
// Cancelling writes "cancel" to the child's stdin (the launcher forwards it to rank 0, which stops
// as on Ctrl-C: a checkpoint, then the worker ranks finish their item and stop). A launch still
// running this long after is sent SIGTERM (OpenMPI: SIGTERM reaches the ranks a second later, then
// SIGKILL), and as long again after that SIGKILL, with its process group.
constexpr auto kTerminateAfter = std::chrono::seconds(20);

std::optional<fs::path> FindProgram(const std::string& name) {
  const auto runnable = [](const fs::path& p) {
    std::error_code ec;
    return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
  };
  if (name.find('/') != std::string::npos) {
    return runnable(name) ? std::optional<fs::path>(fs::absolute(name)) : std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/local/bin:/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / name;
    if (runnable(candidate)) return candidate;
  }
  return std::nullopt;
}

fs::path ThisExecutable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find this executable (/proc/self/exe)");
  return exe;
}

void WriteAtomically(const fs::path& path, const std::string& text) {
  const fs::path partial = path.string() + ".partial";
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + partial.string());
  }
  fs::rename(partial, path);
}

// What explains the launch's end: our own last "hexapod ..." message, else the launcher's last
// lines (mpirun's boxed messages: the rank that died, a refusal to run as root, ...).
std::string LaunchMessage(const fs::path& log) {
  std::string text;
  try {
    text = jobs::ReadFile(log);
  } catch (const std::exception&) {
    return "(no output)";
  }
  if (text.size() > 65536) text.erase(0, text.size() - 65536);
  std::vector<std::string> lines;
  std::stringstream in(text);
  for (std::string line; std::getline(in, line);) {
    line.erase(0, line.find_first_not_of(" \t"));
    if (!line.empty() && line.find_first_not_of("-=*") != std::string::npos) lines.push_back(line);
  }
  for (auto it = lines.rbegin(); it != lines.rend(); ++it) {
    if (it->rfind("hexapod", 0) == 0) return *it;
  }
  if (lines.empty()) return "(no output)";
  std::string tail;
  for (std::size_t i = lines.size() > 4 ? lines.size() - 4 : 0; i < lines.size(); ++i) {
    tail += (tail.empty() ? "" : " ") + lines[i];
  }
  return tail;
}

// The child: its own process group (the server's terminal signals do not reach it; cancelling
// does), SIGTERM when the server's job thread dies (kill -9 of the server leaves no orphan run),
// stdin from `in`, stdout to `out`, stderr to the log, no other descriptors of the server
// (sockets, database).
pid_t Spawn(const std::vector<std::string>& words, int in, int out, int log) {
  std::vector<char*> argv;
  for (const std::string& w : words) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    // Only async-signal-safe calls until exec: the server has other threads.
    ::setpgid(0, 0);
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(in, STDIN_FILENO);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(log, STDERR_FILENO);
    ::syscall(SYS_close_range, 3U, ~0U, 0U);
    struct sigaction dfl = {};
    dfl.sa_handler = SIG_DFL;
    for (int sig : {SIGTERM, SIGINT, SIGPIPE, SIGCHLD}) ::sigaction(sig, &dfl, nullptr);
    sigset_t none;
    ::sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::execv(argv[0], argv.data());
    static const char kFailed[] = "hexapod serve: cannot execute the MPI launcher\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, kFailed, sizeof kFailed - 1);
    ::_exit(127);
  }
  return pid;
}

class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  void reset() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

void WriteAll(int fd, std::string_view text) {
  while (!text.empty()) {
    const ssize_t n = ::write(fd, text.data(), text.size());
    if (n <= 0) return;  // the log is best effort
    text.remove_prefix(static_cast<std::size_t>(n));
  }
}

// Writes to a pipe whose reader may have gone: EPIPE instead of a SIGPIPE that would end the
// server (blocked in this thread for the write, and a pending one consumed).
void WriteWithoutSigpipe(int fd, std::string_view text) {
  sigset_t pipe_only, old_mask;
  ::sigemptyset(&pipe_only);
  ::sigaddset(&pipe_only, SIGPIPE);
  ::pthread_sigmask(SIG_BLOCK, &pipe_only, &old_mask);
  const ssize_t n = ::write(fd, text.data(), text.size());
  if (n < 0 && errno == EPIPE) {
    const timespec zero{0, 0};
    ::sigtimedwait(&pipe_only, nullptr, &zero);
  }
  ::pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
}

// A line of the child's stdout: progress JSON for the job, anything else for the log.
void HandleLine(const std::string& line, const jobs::JobContext& ctx, int log) {
  if (!line.empty() && line.front() == '{') {
    const json j = json::parse(line, nullptr, false);
    if (j.is_object() && j.contains("progress") && j["progress"].is_number()) {
      if (ctx.progress) {
        ctx.progress(std::clamp(j["progress"].get<double>(), 0.0, 1.0),
                     j.value("message", std::string()));
      }
      return;
    }
  }
  WriteAll(log, line + "\n");
}

}  // namespace

std::vector<std::string> SplitCommandLine(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote) {
        quote = 0;
      } else if (c == '\\' && quote == '"' && i + 1 < text.size()) {
        word += text[++i];
      } else {
        word += c;
      }
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == '\\' && i + 1 < text.size()) {
      word += text[++i];
      in_word = true;
    } else if (c == ' ' || c == '\t' || c == '\n') {
      if (in_word) words.push_back(std::move(word));
      word.clear();
      in_word = false;
    } else {
      word += c;
      in_word = true;
    }
  }
  if (quote != 0) throw std::invalid_argument(std::string("unterminated ") + quote + " quote");
  if (in_word) words.push_back(std::move(word));
  return words;
}

void ValidateMpiLaunch(const MpiLaunchConfig& config) {
  std::vector<std::string> words;
  try {
    words = SplitCommandLine(config.launch);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--mpi-launch: " + std::string(e.what()));
  }
  if (words.empty()) {
    throw std::invalid_argument(
        "--mpi-launch: empty; expected the launcher and its options, e.g. \"mpirun -np 4\"");
  }
  if (!FindProgram(words[0])) {
    throw std::invalid_argument("--mpi-launch: '" + words[0] +
                                "' is not an executable program on PATH (OpenMPI's mpirun: "
                                "apt-get install openmpi-bin)");
  }
  if (!config.hostfile.empty()) {
    std::ifstream in(config.hostfile);
    if (!in || fs::is_directory(config.hostfile)) {
      throw std::invalid_argument("--mpi-hostfile " + config.hostfile.string() +
                                  ": cannot read it");
    }
  }
  if (!config.program.empty() && !FindProgram(fs::absolute(config.program).string())) {
    throw std::invalid_argument("the hexapod program " + config.program.string() +
                                " is not executable");
  }
}

std::vector<std::string> MpiLaunchCommand(const MpiLaunchConfig& config, const fs::path& spec_file,
                                          const jobs::JobContext& ctx) {
  std::vector<std::string> words = SplitCommandLine(config.launch);
  if (words.empty()) throw std::invalid_argument("--mpi-launch: empty");
  if (const auto found = FindProgram(words[0])) words[0] = found->string();
  if (!config.hostfile.empty()) {
    words.push_back("--hostfile");
    words.push_back(fs::absolute(config.hostfile).string());
  }
  // Absolute paths: rank 0 may start in another directory, or on another node sharing them.
  words.push_back(config.program.empty() ? ThisExecutable().string()
                                         : fs::absolute(config.program).string());
  words.push_back("run");
  words.push_back(fs::absolute(spec_file).string());
  words.push_back("--out");
  words.push_back(fs::absolute(ctx.out_dir).string());
  words.push_back("--workers");
  words.push_back(std::to_string(std::max(1, ctx.workers)));
  words.push_back("--progress-json");
  words.push_back("--stdin-cancel");
  if (ctx.resume) words.push_back("--resume");
  return words;
}

jobs::JobOutcome RunJobOnMpi(const MpiLaunchConfig& config, const json& spec,
                             const jobs::JobContext& ctx) {
  // 1. The spec for the child, its references resolved to files (`hexapod run` reads paths).
  json child_spec = spec;
  if (child_spec.contains("init") && child_spec["init"].is_array() && ctx.resolve) {
    for (json& ref : child_spec["init"]) {
      if (ref.is_string())
        ref = fs::absolute(ctx.resolve(ref.get<std::string>(), "model")).string();
    }
  }
  const fs::path spec_file = ctx.out_dir / kSpecFile;
  WriteAtomically(spec_file, child_spec.dump(2) + "\n");
  const std::vector<std::string> command = MpiLaunchCommand(config, spec_file, ctx);

  // 2. Start it: stdout through a pipe (progress), stderr into the log (kept over restarts).
  const fs::path log_path = ctx.out_dir / kLogFile;
  const Fd log(::open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
  if (log.get() < 0) throw std::runtime_error("cannot write " + log_path.string());
  std::string line_of_command;
  for (const std::string& w : command) line_of_command += (line_of_command.empty() ? "" : " ") + w;
  WriteAll(log.get(), "$ " + line_of_command + "\n");
  int out_fds[2], in_fds[2];
  if (::pipe2(out_fds, O_CLOEXEC) != 0 || ::pipe2(in_fds, O_CLOEXEC) != 0) {
    throw std::runtime_error("pipe2 failed");
  }
  Fd out(out_fds[0]), control(in_fds[1]);
  pid_t pid = 0;
  {
    // The parent's copies of the child's ends close once the child has them.
    const Fd out_end(out_fds[1]), in_end(in_fds[0]);
    pid = Spawn(command, in_end.get(), out_end.get(), log.get());
  }
  if (ctx.progress) ctx.progress(0.0, "starting on MPI: " + config.launch);

  // 3. Follow it: progress lines, cancellation (stdin, then signals), its end.
  std::string pending;
  std::optional<Clock::time_point> cancelled_at;
  int escalation = 0;  // 1: SIGTERM sent, 2: SIGKILL sent
  bool exited = false;
  int status = 0;
  while (true) {
    if (!cancelled_at && ctx.cancel != nullptr && ctx.cancel->load()) {
      WriteWithoutSigpipe(control.get(), "cancel\n");
      control.reset();
      cancelled_at = Clock::now();
    }
    if (cancelled_at && escalation < 2 &&
        Clock::now() - *cancelled_at > (escalation + 1) * kTerminateAfter) {
      if (escalation == 0) {
        ::kill(pid, SIGTERM);
      } else {
        ::kill(-pid, SIGKILL);
      }
      ++escalation;
    }
    if (out.get() >= 0) {
      pollfd p{out.get(), POLLIN, 0};
      if (::poll(&p, 1, 100) > 0) {
        char buf[4096];
        const ssize_t n = ::read(out.get(), buf, sizeof buf);
        if (n > 0) {
          pending.append(buf, static_cast<std::size_t>(n));
          for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos;) {
            HandleLine(pending.substr(0, nl), ctx, log.get());
            pending.erase(0, nl + 1);
          }
        } else if (n == 0 || (errno != EINTR && errno != EAGAIN)) {
          out.reset();  // every writer closed it
        }
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!exited && ::waitpid(pid, &status, WNOHANG) == pid) exited = true;
    // Ended: read what it left in the pipe without waiting for a grandchild that may hold it.
    if (exited) {
      if (out.get() >= 0) {
        ::fcntl(out.get(), F_SETFL, O_NONBLOCK);
        char buf[4096];
        for (ssize_t n; (n = ::read(out.get(), buf, sizeof buf)) > 0;) {
          pending.append(buf, static_cast<std::size_t>(n));
        }
      }
      break;
    }
  }
  std::stringstream rest(pending);
  for (std::string line; std::getline(rest, line);) HandleLine(line, ctx, log.get());

  // 4. Its outcome, as RunJob's.
  if (ctx.cancel != nullptr && ctx.cancel->load()) throw jobs::JobCancelled();
  const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
  if (!ok) {
    const std::string how = WIFEXITED(status)
                                ? "exited with " + std::to_string(WEXITSTATUS(status))
                                : "was killed by signal " + std::to_string(WTERMSIG(status));
    const std::string message = LaunchMessage(log_path);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 2) throw jobs::JobInputError(message);
    throw std::runtime_error("the MPI launch (" + config.launch + ") " + how + ": " + message);
  }
  json result = json::parse(jobs::ReadFile(ctx.out_dir / "result.json"));
  if (spec.contains("init")) {
    // The result reports the spec as submitted (server references), as in the server.
    result["job"]["spec"]["init"] = spec["init"];
    WriteAtomically(ctx.out_dir / "result.json", result.dump(2) + "\n");
  }
  jobs::JobOutcome outcome;
  for (const json& a : result.at("job").at("artifacts")) {
    outcome.artifacts.push_back({a.at("name").get<std::string>(),
                                 a.at("content_type").get<std::string>(),
                                 a.at("role").get<std::string>()});
  }
  outcome.artifacts.push_back({"result.json", "application/json", "data"});
  outcome.artifacts.push_back({kLogFile, "text/plain", "log"});
  outcome.result = std::move(result);
  return outcome;
}

}  // namespace hexapod::mpi
