#pragma once
// Classroom access: who is calling. Without a tokens file everyone is the local teacher (and the
// server only listens on loopback); with one, every call carries a bearer token from it.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace hexapod::server {

enum class Role { kTeacher, kStudent };
std::string_view RoleName(Role role);

struct Identity {
  std::string name;
  Role role = Role::kTeacher;
  bool teacher() const { return role == Role::kTeacher; }
  /// May this caller see and change a resource owned by `owner`?
  bool Owns(std::string_view owner) const { return teacher() || owner == name; }
};

struct TokenEntry {
  std::string name;
  Role role = Role::kStudent;
  std::string token;
};

/// Parses a tokens file: one `NAME ROLE TOKEN` per line (ROLE teacher|student, TOKEN at least 16
/// characters of [A-Za-z0-9_-]), blank lines and `#` comments ignored. Throws
/// std::invalid_argument naming the line for a malformed line, a duplicate name or token.
std::vector<TokenEntry> ParseTokens(std::string_view text, const std::string& file_name);

/// Immutable after construction: read from any thread.
class Auth {
 public:
  /// No tokens: open access as the local teacher.
  Auth() = default;
  explicit Auth(std::vector<TokenEntry> entries);
  /// Reads and parses the file; throws std::invalid_argument naming it.
  static Auth FromFile(const std::string& path);

  bool enabled() const { return !entries_.empty(); }
  /// The identity of an `Authorization` header value ("Bearer TOKEN") or a bare token; nullopt
  /// when auth is enabled and the token is missing or unknown. Constant-time in the token.
  std::optional<Identity> Authenticate(std::string_view token) const;
  /// Whether `name` is a teacher in the tokens file ("local" when auth is off).
  bool IsTeacher(std::string_view name) const;

 private:
  std::vector<TokenEntry> entries_;
};

}  // namespace hexapod::server
