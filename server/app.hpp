#pragma once
// The server's parts as the request handlers see them. Built by RunServer, read-only afterwards
// apart from the managers, which are thread-safe.

#include <atomic>
#include <chrono>
#include <filesystem>
#include <memory>
#include <string>

#include "server/auth.hpp"
#include "server/job_manager.hpp"
#include "server/model_library.hpp"
#include "server/render_worker.hpp"
#include "server/router.hpp"
#include "server/server.hpp"
#include "server/session_manager.hpp"
#include "server/store.hpp"
#include "server/websocket_session.hpp"

namespace hexapod::server {

struct App {
  ServerConfig config;
  Auth auth;
  Store* store = nullptr;
  SessionManager* sessions = nullptr;
  JobManager* jobs = nullptr;
  ModelLibrary* models = nullptr;
  RenderWorker* render = nullptr;
  Router router;
  std::filesystem::path static_root;  ///< canonical when it exists; empty: no dashboard files
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  std::atomic<bool> stopping{false};  ///< set at shutdown: new requests get 503
};

void AddSystemRoutes(App& app);
void AddSessionRoutes(App& app);
void AddJobRoutes(App& app);
void AddModelRoutes(App& app);

/// The channel of a WebSocket upgrade, or ApiError (404 unknown target or id). `query` carries
/// the client's first settings (telemetry_hz).
std::shared_ptr<WsChannel> OpenChannel(App& app, const Identity& who, std::string_view path,
                                       std::string_view query);

/// A dashboard file for GET/HEAD outside /api/, or ApiError 404. Only regular files under the
/// static root: no "..", no hidden files, no symlinks out.
Reply ServeStatic(const App& app, const Request& req, std::string_view path);

/// api/openapi.yaml, embedded at build time.
std::string_view OpenApiText();

}  // namespace hexapod::server
