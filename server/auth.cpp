#include "server/auth.hpp"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace hexapod::server {
namespace {

bool TokenChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

// Compares every byte whatever the first difference, so response time says nothing about how
// much of a guessed token was right.
bool SameToken(std::string_view a, std::string_view b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) {
    diff |= static_cast<unsigned char>(a[i] ^ (i < b.size() ? b[i] : 0));
  }
  return diff == 0;
}

}  // namespace

std::string_view RoleName(Role role) { return role == Role::kTeacher ? "teacher" : "student"; }

std::vector<TokenEntry> ParseTokens(std::string_view text, const std::string& file_name) {
  std::vector<TokenEntry> entries;
  std::set<std::string> names, tokens;
  std::istringstream in{std::string(text)};
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream fields(line);
    std::string name, role, token, extra;
    if (!(fields >> name)) continue;  // blank or comment
    const std::string where = file_name + ":" + std::to_string(number) + ": ";
    if (!(fields >> role >> token) || (fields >> extra)) {
      throw std::invalid_argument(where + "expected NAME ROLE TOKEN");
    }
    TokenEntry e;
    e.name = name;
    if (role == "teacher") {
      e.role = Role::kTeacher;
    } else if (role == "student") {
      e.role = Role::kStudent;
    } else {
      throw std::invalid_argument(where + "role must be teacher or student, got '" + role + "'");
    }
    if (token.size() < 16 || !std::all_of(token.begin(), token.end(), TokenChar)) {
      throw std::invalid_argument(where +
                                  "a token needs at least 16 characters of A-Z a-z 0-9 _ -");
    }
    e.token = token;
    if (!names.insert(name).second) throw std::invalid_argument(where + "duplicate name " + name);
    if (!tokens.insert(token).second) throw std::invalid_argument(where + "duplicate token");
    entries.push_back(std::move(e));
  }
  if (entries.empty()) throw std::invalid_argument(file_name + ": no tokens in the file");
  return entries;
}

Auth::Auth(std::vector<TokenEntry> entries) : entries_(std::move(entries)) {}

Auth Auth::FromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--tokens: cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return Auth(ParseTokens(text.str(), path));
}

std::optional<Identity> Auth::Authenticate(std::string_view token) const {
  if (!enabled()) return Identity{"local", Role::kTeacher};
  constexpr std::string_view kBearer = "Bearer ";
  if (token.substr(0, kBearer.size()) == kBearer) token.remove_prefix(kBearer.size());
  if (token.empty()) return std::nullopt;
  const TokenEntry* found = nullptr;
  for (const auto& e : entries_) {
    if (SameToken(token, e.token)) found = &e;
  }
  if (!found) return std::nullopt;
  return Identity{found->name, found->role};
}

bool Auth::IsTeacher(std::string_view name) const {
  if (!enabled()) return name == "local";
  return std::any_of(entries_.begin(), entries_.end(), [name](const TokenEntry& e) {
    return e.name == name && e.role == Role::kTeacher;
  });
}

}  // namespace hexapod::server
