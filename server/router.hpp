#pragma once
// Maps (method, path) to a handler. Patterns are literal segments and "{name}" captures:
// "/api/sessions/{id}/joints/{selector}/gains". No regexes: every route is one readable line.

#include <functional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "server/auth.hpp"
#include "server/http_util.hpp"

namespace hexapod::server {

using FileResponse = http::response<http::file_body>;
/// What a handler answers: a body in memory, or a file streamed from disk (artifacts).
using Reply = std::variant<Response, FileResponse>;

struct RequestContext {
  const Request& req;
  const Identity& who;
  std::vector<std::string> params;  ///< the pattern's captures, in order, percent-decoded
  std::string_view query;           ///< after '?', without it
};

using Handler = std::function<Reply(const RequestContext&)>;

/// Built once at start-up, then read-only: safe to use from every I/O thread.
class Router {
 public:
  void Add(http::verb method, std::string pattern, Handler handler);
  /// The handler for the request, with its captures in `params`. Throws ApiError 404 when no
  /// pattern matches the path, 405 (with the allowed methods) when only the method is wrong.
  const Handler& Match(http::verb method, std::string_view path,
                       std::vector<std::string>& params) const;

 private:
  struct Route {
    http::verb method;
    std::vector<std::string> segments;  ///< "{...}" captures
    std::string pattern;
    Handler handler;
  };
  static bool Matches(const Route& r, const std::vector<std::string_view>& parts,
                      std::vector<std::string>& params);
  std::vector<Route> routes_;
};

/// Splits "/a/b/c" into {"a", "b", "c"}; empty segments (from "//" or a trailing '/') are kept
/// so that such paths match no route.
std::vector<std::string_view> SplitPath(std::string_view path);

}  // namespace hexapod::server
