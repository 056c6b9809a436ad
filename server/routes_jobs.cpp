// /api/jobs...: batch jobs over REST, and their progress events over WebSocket.

#include "server/app.hpp"

namespace hexapod::server {

using nlohmann::json;

namespace {

// A job's progress to one socket: the current state at once, then every update.
class JobEvents : public WsChannel {
 public:
  JobEvents(App& app, Identity who, std::string id) : app_(app), who_(std::move(who)), id_(id) {}
  // Protocol: one "progress" with the current figures at once, "progress" updates, a final
  // "state" with the whole job, then a normal close (at once for a job already finished).
  void Open(const std::shared_ptr<WebsocketSession>& ws) override {
    app_.jobs->Watch(id_, ws);
    const JobRow row = app_.jobs->Get(who_, id_);
    const json now = {{"type", "progress"},
                      {"progress", row.progress},
                      {"message", row.message},
                      {"state", row.state}};
    ws->Send(std::make_shared<const std::string>(now.dump()), false);
    if (row.state == "succeeded" || row.state == "failed" || row.state == "cancelled") {
      const json state = {{"type", "state"}, {"job", app_.jobs->ToJson(row)}};
      ws->Send(std::make_shared<const std::string>(state.dump()), false);
      ws->Close(websocket::close_code::normal, "job finished");
    }
  }
  void OnMessage(WebsocketSession& ws, std::string_view) override {
    const json msg = {{"type", "error"},
                      {"id", nullptr},
                      {"error",
                       {{"code", "bad_request"},
                        {"message", "job event streams take no commands"},
                        {"details", nullptr}}}};
    ws.Send(std::make_shared<const std::string>(msg.dump()), false);
  }
  void Closed(WebsocketSession& ws) override { app_.jobs->Unwatch(id_, &ws); }

 private:
  App& app_;
  const Identity who_;
  const std::string id_;
};

}  // namespace

void AddJobRoutes(App& app) {
  auto& r = app.router;
  r.Add(http::verb::post, "/api/jobs", [&app](const RequestContext& c) -> Reply {
    const JobRow row = app.jobs->Submit(c.who, ParseBody(c.req));
    auto res = JsonResponse(c.req, http::status::accepted, app.jobs->ToJson(row));
    res.set(http::field::location, "/api/jobs/" + row.id);
    return res;
  });
  r.Add(http::verb::get, "/api/jobs", [&app](const RequestContext& c) -> Reply {
    json list = json::array();
    for (const auto& row : app.jobs->List(c.who)) list.push_back(app.jobs->ToJson(row));
    return JsonResponse(c.req, http::status::ok, {{"jobs", list}});
  });
  r.Add(http::verb::get, "/api/jobs/{id}", [&app](const RequestContext& c) -> Reply {
    return JsonResponse(c.req, http::status::ok,
                        app.jobs->ToJson(app.jobs->Get(c.who, c.params[0])));
  });
  r.Add(http::verb::post, "/api/jobs/{id}/cancel", [&app](const RequestContext& c) -> Reply {
    return JsonResponse(c.req, http::status::ok,
                        app.jobs->ToJson(app.jobs->Cancel(c.who, c.params[0])));
  });
  r.Add(http::verb::get, "/api/jobs/{id}/result", [&app](const RequestContext& c) -> Reply {
    const JobRow row = app.jobs->Get(c.who, c.params[0]);
    if (row.state != "succeeded" || !row.result_json) {
      throw ApiError(http::status::conflict, "conflict",
                     "job " + row.id + " is " + row.state + "; a result exists once it succeeded",
                     {{"state", row.state}});
    }
    return MakeResponse(c.req, http::status::ok, *row.result_json, "application/json");
  });
  r.Add(http::verb::get, "/api/jobs/{id}/artifacts/{name}",
        [&app](const RequestContext& c) -> Reply {
          std::string type;
          const auto path = app.jobs->ArtifactPath(c.who, c.params[0], c.params[1], type);
          http::file_body::value_type body;
          beast::error_code ec;
          body.open(path.c_str(), beast::file_mode::scan, ec);
          if (ec) throw NotFound("artifact file '" + c.params[1] + "'");
          FileResponse res{http::status::ok, c.req.version()};
          res.set(http::field::server, "hexapod");
          res.set(http::field::content_type, type);
          res.set(http::field::content_disposition, "attachment; filename=\"" + c.params[1] + "\"");
          res.keep_alive(c.req.keep_alive());
          res.body() = std::move(body);
          res.prepare_payload();
          return res;
        });
}

std::shared_ptr<WsChannel> OpenSessionChannel(App& app, const Identity& who, const std::string& id,
                                              std::string_view query);

std::shared_ptr<WsChannel> OpenChannel(App& app, const Identity& who, std::string_view path,
                                       std::string_view query) {
  const auto parts = SplitPath(path);
  if (parts.size() == 4 && parts[0] == "api" && parts[1] == "sessions" && parts[3] == "stream") {
    return OpenSessionChannel(app, who, std::string(parts[2]), query);
  }
  if (parts.size() == 4 && parts[0] == "api" && parts[1] == "jobs" && parts[3] == "events") {
    const std::string id(parts[2]);
    app.jobs->Get(who, id);  // 404 before the upgrade
    return std::make_shared<JobEvents>(app, who, id);
  }
  throw ApiError(http::status::not_found, "not_found",
                 "no WebSocket endpoint at " + std::string(path));
}

}  // namespace hexapod::server
