// `hexapod tokens`: a classroom's tokens file (docs/teaching.md) in the format `hexapod serve
// --tokens` reads (server/auth.hpp): one teacher line per --teacher, then student01..studentNN,
// each with a fresh token from OpenSSL's CSPRNG.

#include <fcntl.h>
#include <openssl/rand.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "server/auth.hpp"
#include "server/cli/command.hpp"

namespace hexapod::cli {
namespace {

struct TokensOptions {
  int students = 0;
  std::vector<std::string> teachers;
  std::string student_prefix = "student";
  std::string out;
  bool force = false;
};

// 24 symbols of a 64-symbol alphabet: 144 bits, and a byte masked to 6 bits picks each symbol
// with equal probability (256 is a multiple of 64), so the mapping adds no bias.
constexpr int kTokenLength = 24;
constexpr std::string_view kAlphabet =
    "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
static_assert(kAlphabet.size() == 64);

// A name is one whitespace-free field of the file and must not start a comment, so it is kept
// to characters that also read well in logs and the dashboard.
bool ValidName(std::string_view name) {
  return !name.empty() && name.size() <= 64 && std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.' || c == '@';
  });
}

std::string NewToken() {
  unsigned char bytes[kTokenLength];
  if (RAND_bytes(bytes, sizeof bytes) != 1) {
    throw std::runtime_error("the system's random number generator failed (OpenSSL RAND_bytes)");
  }
  std::string token(kTokenLength, ' ');
  for (int i = 0; i < kTokenLength; ++i) token[i] = kAlphabet[bytes[i] & 63];
  return token;
}

struct Line {
  std::string name;
  std::string_view role;
};

// Teachers first, then the students numbered with at least two digits (student01, student02, …).
// Throws std::invalid_argument for a bad or repeated name.
std::vector<Line> ClassList(const TokensOptions& o) {
  std::vector<Line> lines;
  for (const auto& t : o.teachers) lines.push_back({t, "teacher"});
  const int width = std::max(2, static_cast<int>(std::to_string(o.students).size()));
  for (int i = 1; i <= o.students; ++i) {
    std::string number = std::to_string(i);
    number.insert(0, static_cast<std::size_t>(width) - number.size(), '0');
    lines.push_back({o.student_prefix + number, "student"});
  }
  std::set<std::string> seen;
  for (const auto& l : lines) {
    if (!ValidName(l.name)) {
      throw std::invalid_argument("name '" + l.name +
                                  "': use 1 to 64 characters of A-Z a-z 0-9 _ - . @");
    }
    if (!seen.insert(l.name).second) throw std::invalid_argument("name '" + l.name + "' twice");
  }
  return lines;
}

std::string UtcNow() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::string FileText(const std::vector<Line>& lines) {
  std::size_t name_width = 0;
  for (const auto& l : lines) name_width = std::max(name_width, l.name.size());
  std::string text =
      "# Hexapod Lab tokens for `hexapod serve --tokens FILE`: NAME ROLE TOKEN per line.\n"
      "# Made by `hexapod tokens` at " +
      UtcNow() +
      ". A token is a password: hand each person only their own line.\n"
      "# The server reads this file when it starts: restart it after a change.\n";
  for (const auto& l : lines) {
    text += l.name + std::string(name_width + 2 - l.name.size(), ' ') + std::string(l.role) + "  " +
            NewToken() + "\n";
  }
  return text;
}

bool WriteAll(int fd, const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return ::fsync(fd) == 0;
}

// Opens `path` for writing with mode 0600 from the first byte (never readable by others, whatever
// the umask); O_EXCL unless replacing is allowed. -1 with errno set on failure.
int OpenPrivate(const std::string& path, bool exclusive) {
  const int flags = O_WRONLY | O_CREAT | O_CLOEXEC | (exclusive ? O_EXCL : O_TRUNC);
  const int fd = ::open(path.c_str(), flags, S_IRUSR | S_IWUSR);
  if (fd >= 0 && ::fchmod(fd, S_IRUSR | S_IWUSR) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

// Without --force an existing file is never touched (O_EXCL); with it the new file is written
// beside it and renamed over it, so a failed write leaves the old tokens in place.
int WriteTokensFile(const TokensOptions& o, const std::string& text) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(o.out, ec)) {
    std::fprintf(stderr, "hexapod tokens: --out %s is a directory\n", o.out.c_str());
    return kExitBadInput;
  }
  if (!o.force && fs::exists(fs::symlink_status(o.out, ec))) {
    std::fprintf(stderr,
                 "hexapod tokens: %s exists; pass --force to replace it (its tokens stop "
                 "working when the server restarts)\n",
                 o.out.c_str());
    return kExitBadInput;
  }
  const std::string target = o.force ? o.out + ".partial" : o.out;
  const int fd = OpenPrivate(target, !o.force);
  if (fd < 0) {
    std::fprintf(stderr, "hexapod tokens: cannot create %s: %s\n", target.c_str(),
                 std::strerror(errno));
    return errno == EEXIST ? kExitBadInput : kExitFailure;
  }
  const bool written = WriteAll(fd, text);
  const int saved_errno = errno;
  ::close(fd);
  if (!written || (o.force && std::rename(target.c_str(), o.out.c_str()) != 0)) {
    const int why = written ? errno : saved_errno;
    std::remove(target.c_str());
    std::fprintf(stderr, "hexapod tokens: cannot write %s: %s\n", o.out.c_str(),
                 std::strerror(why));
    return kExitFailure;
  }
  return kExitOk;
}

int RunTokens(const TokensOptions& o) {
  std::vector<Line> lines;
  try {
    lines = ClassList(o);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod tokens: %s\n", e.what());
    return kExitBadInput;
  }
  const std::string text = FileText(lines);
  // The server's own parser must accept what we write: a mismatch is a bug here, not bad input.
  server::ParseTokens(text, "generated tokens");

  if (o.out.empty() || o.out == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    return std::fflush(stdout) == 0 ? kExitOk : kExitFailure;
  }
  const int code = WriteTokensFile(o, text);
  if (code == kExitOk) {
    std::fprintf(stderr,
                 "hexapod tokens: %zu teacher(s) and %d student(s) -> %s (mode 0600)\n"
                 "  serve with: hexapod serve --host 0.0.0.0 --tokens %s\n",
                 o.teachers.size(), o.students, o.out.c_str(), o.out.c_str());
  }
  return code;
}

}  // namespace

Command AddTokensCommand(CLI::App& root) {
  auto o = std::make_shared<TokensOptions>();
  CLI::App* app = root.add_subcommand(
      "tokens", "Write a classroom tokens file for `serve --tokens` (random tokens, mode 0600)");
  app->add_option("--students", o->students, "Student lines: student01, student02, ...")
      ->required()
      ->check(CLI::Range(0, 999));
  app->add_option("--teacher", o->teachers, "A teacher's name (repeat for more teachers)")
      ->required()
      ->take_all();
  app->add_option("--student-prefix", o->student_prefix, "Students are PREFIX01, PREFIX02, ...")
      ->capture_default_str();
  app->add_option("--out", o->out, "The file to write (default or '-': standard output)");
  app->add_flag("--force", o->force, "Replace an existing --out file");
  return {app, [o] { return RunTokens(*o); }};
}

}  // namespace hexapod::cli
