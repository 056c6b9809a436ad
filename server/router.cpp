#include "server/router.hpp"

namespace hexapod::server {

std::vector<std::string_view> SplitPath(std::string_view path) {
  std::vector<std::string_view> parts;
  if (path.empty() || path.front() != '/') return parts;
  path.remove_prefix(1);
  while (true) {
    const auto slash = path.find('/');
    parts.push_back(path.substr(0, slash));
    if (slash == std::string_view::npos) break;
    path.remove_prefix(slash + 1);
  }
  return parts;
}

void Router::Add(http::verb method, std::string pattern, Handler handler) {
  Route r{method, {}, pattern, std::move(handler)};
  for (auto part : SplitPath(pattern)) r.segments.emplace_back(part);
  routes_.push_back(std::move(r));
}

bool Router::Matches(const Route& r, const std::vector<std::string_view>& parts,
                     std::vector<std::string>& params) {
  if (r.segments.size() != parts.size()) return false;
  std::vector<std::string> captured;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const auto& seg = r.segments[i];
    if (!seg.empty() && seg.front() == '{') {
      auto decoded = PercentDecode(parts[i]);
      if (!decoded || decoded->empty() || decoded->find('/') != std::string::npos) return false;
      captured.push_back(std::move(*decoded));
    } else if (seg != parts[i]) {
      return false;
    }
  }
  params = std::move(captured);
  return true;
}

const Handler& Router::Match(http::verb method, std::string_view path,
                             std::vector<std::string>& params) const {
  const auto parts = SplitPath(path);
  std::string allowed;
  nlohmann::json allow = nlohmann::json::array();
  for (const auto& r : routes_) {
    std::vector<std::string> captured;
    if (!Matches(r, parts, captured)) continue;
    if (r.method == method) {
      params = std::move(captured);
      return r.handler;
    }
    allowed += (allowed.empty() ? "" : ", ") + std::string(http::to_string(r.method));
    allow.push_back(std::string(http::to_string(r.method)));
  }
  if (!allowed.empty()) {
    throw ApiError(http::status::method_not_allowed, "method_not_allowed",
                   std::string(http::to_string(method)) + " is not allowed on " +
                       std::string(path) + " (allowed: " + allowed + ")",
                   {{"allow", allow}});
  }
  throw ApiError(http::status::not_found, "not_found", "no such endpoint: " + std::string(path));
}

}  // namespace hexapod::server
