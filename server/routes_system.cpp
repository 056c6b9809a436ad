// GET /api/health, /api/version, /api/openapi.yaml, /api/me, and the dashboard's static files.

#include <spdlog/spdlog.h>

#include <fstream>
#include <sstream>

#include "server/app.hpp"
#include "server/version.hpp"

namespace hexapod::server {

using nlohmann::json;

void AddSystemRoutes(App& app) {
  app.router.Add(http::verb::get, "/api/health", [&app](const RequestContext& c) -> Reply {
    const double uptime =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - app.started).count();
    return JsonResponse(c.req, http::status::ok,
                        {{"status", "ok"},
                         {"uptime_s", std::round(uptime * 1000) / 1000},
                         {"sessions", app.sessions->count()},
                         {"jobs_running", app.jobs->running()},
                         {"jobs_queued", app.jobs->queued()}});
  });
  app.router.Add(http::verb::get, "/api/version", [](const RequestContext& c) -> Reply {
    return JsonResponse(c.req, http::status::ok,
                        {{"version", kVersion}, {"git", kGitHash}, {"schema_version", 1}});
  });
  app.router.Add(http::verb::get, "/api/openapi.yaml", [](const RequestContext& c) -> Reply {
    return MakeResponse(c.req, http::status::ok, std::string(OpenApiText()), "application/yaml");
  });
  app.router.Add(http::verb::get, "/api/me", [](const RequestContext& c) -> Reply {
    return JsonResponse(c.req, http::status::ok,
                        {{"name", c.who.name}, {"role", RoleName(c.who.role)}});
  });
}

namespace {

std::string_view ContentType(const std::filesystem::path& p) {
  const std::string ext = p.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".png") return "image/png";
  if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".woff2") return "font/woff2";
  if (ext == ".map") return "application/json";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace

Reply ServeStatic(const App& app, const Request& req, std::string_view path) {
  const auto not_found = [&] { return NotFound("file " + std::string(path)); };
  if (app.static_root.empty()) throw not_found();
  // Decode, then refuse anything that is not a plain relative path of visible names.
  auto decoded = PercentDecode(path);
  if (!decoded || decoded->empty() || decoded->front() != '/') throw not_found();
  std::string rel = decoded->substr(1);
  if (rel.empty() || rel.back() == '/') rel += "index.html";
  if (rel.find('\\') != std::string::npos) throw not_found();
  // SplitPath's views point into its argument: a named string, not a temporary of the range-for
  // (that one would be gone before the loop body reads the views).
  const std::string slashed = "/" + rel;
  for (auto part : SplitPath(slashed)) {
    if (part.empty() || part.front() == '.') throw not_found();  // "..", ".", hidden files, "//"
  }
  const std::filesystem::path file = app.static_root / rel;
  std::error_code ec;
  const auto canonical = std::filesystem::canonical(file, ec);
  if (ec || !std::filesystem::is_regular_file(canonical, ec)) {
    // Logged: under a dashboard page's own URLs a missing file means a broken install.
    spdlog::info("event=static_not_found file=\"{}\" reason=\"{}\"", file.string(),
                 ec ? ec.message() : "not a regular file");
    throw not_found();
  }
  // app.static_root is canonical (server.cpp): the file must lie under it, not be reached
  // through a symlink pointing out of it.
  const auto [end, _] = std::mismatch(app.static_root.begin(), app.static_root.end(),
                                      canonical.begin(), canonical.end());
  if (end != app.static_root.end()) {
    spdlog::info("event=static_not_found file=\"{}\" reason=\"outside the static root {}\"",
                 canonical.string(), app.static_root.string());
    throw not_found();
  }

  http::file_body::value_type body;
  beast::error_code bec;
  body.open(canonical.c_str(), beast::file_mode::scan, bec);
  // It exists, so this is the server's trouble (e.g. out of file descriptors), not a 404.
  if (bec) {
    throw ApiError(http::status::internal_server_error, "internal",
                   "cannot open " + std::string(path) + ": " + bec.message());
  }
  FileResponse res{http::status::ok, req.version()};
  res.set(http::field::server, "hexapod");
  res.set(http::field::content_type, ContentType(canonical));
  res.set(http::field::cache_control, "no-cache");
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

}  // namespace hexapod::server
