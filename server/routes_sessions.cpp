// /api/sessions...: live sessions over REST, and their WebSocket stream.

#include "api/schema.hpp"
#include "server/app.hpp"
#include "server/render_worker.hpp"

namespace hexapod::server {

using nlohmann::json;

namespace {

json DivergenceJson(const std::optional<Divergence>& d) {
  if (!d) return nullptr;
  return {{"t_s", d->t_s}, {"reason", d->reason}};
}

json SessionJson(const SessionRunner& s) {
  const SessionStatus st = s.Status();
  return {{"id", s.id()},
          {"name", s.name()},
          {"owner", s.owner()},
          {"created_at", FormatTime(s.created_ms())},
          {"config", api::ToJson(s.config())},
          {"state",
           {{"status", st.status},
            {"speed", api::SpeedToJson(st.speed)},
            {"time_s", st.time_s},
            {"steps", st.steps},
            {"fallen", st.fallen},
            {"divergence", DivergenceJson(st.divergence)},
            {"watchers", st.watchers}}}};
}

json ControllerJson(const ControllerDesc& d) {
  if (d.kind == "lcnn") return {{"kind", "lcnn"}, {"model_id", d.model_id}};
  return {{"kind", "pid"}, {"gains", api::ToJson(d.gains)}};
}

json JointsJson(const SessionRunner& s, const std::vector<int>& joints) {
  const auto controllers = s.Controllers();
  const auto snap = s.Snapshot();
  json out = json::array();
  for (int j : joints) {
    out.push_back({{"name", JointName(j)},
                   {"index", j},
                   {"leg", LegOf(j)},
                   {"kind", JointKindName(KindOf(j))},
                   {"controller", ControllerJson(controllers[j])},
                   {"angle_deg", snap.angle_deg[j]},
                   {"target_deg", snap.target_deg[j]},
                   {"torque_nm", snap.torque_nm[j]}});
  }
  return {{"joints", out}};
}

std::vector<int> AllJoints() {
  std::vector<int> all(kJointCount);
  for (int j = 0; j < kJointCount; ++j) all[j] = j;
  return all;
}

std::vector<int> Joints(const std::string& selector) {
  try {
    return SelectJoints(selector);
  } catch (const std::invalid_argument& e) {
    throw NotFound(std::string("joint selector: ") + e.what() + "; the joint");
  }
}

template <typename F>
auto Decoding(F&& f) {
  // A document the schema accepted but the codec refused (a preset name, an unreachable gait):
  // 400 naming the field, like a schema problem.
  try {
    return f();
  } catch (const api::SchemaError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw Invalid(e.what());
  }
}

// Commands answer with the state after them: wait (briefly) until the runner applied them.
void Await(std::future<void> done) { done.wait_for(std::chrono::seconds(10)); }

// The commands REST and WebSocket share. Each validates fully before touching the session.
void ApplyControl(SessionRunner& s, const json& body) {
  const std::string action = body.at("action");
  if ((action == "play" || action == "step") && s.Status().divergence) {
    throw ApiError(http::status::conflict, "conflict",
                   "the session diverged (" + s.Status().divergence->reason +
                       "); reset it before playing or stepping");
  }
  if (action == "play") {
    Await(s.Play());
  } else if (action == "pause") {
    Await(s.Pause());
  } else if (action == "step") {
    Await(s.Step(body.value("steps", 1)));
  } else if (action == "reset") {
    Await(s.Reset());
  } else if (action == "speed") {
    if (!body.contains("speed")) {
      throw Invalid("speed: required for the speed action (0.1 to 10, or \"max\")", "/speed");
    }
    const json& v = body["speed"];
    Await(s.SetSpeed(v == "max" ? std::nullopt : std::optional<double>(v.get<double>())));
  }
}

std::vector<int> ApplyGains(SessionRunner& s, const std::string& selector, const json& body) {
  const auto joints = Joints(selector);
  ControllerDesc d;
  d.gains = Decoding([&] { return api::PidGainsFromJson(body); });
  Await(s.SetController(joints, d));
  return joints;
}

std::vector<int> ApplyController(App& app, const Identity& who, SessionRunner& s,
                                 const std::string& selector, const json& body) {
  const auto joints = Joints(selector);
  if (body.at("kind") == "lcnn") {
    ControllerDesc d;
    d.kind = "lcnn";
    d.model_id = body.at("model_id");
    try {
      d.model = app.models->Load(who, d.model_id);
    } catch (const ApiError& e) {
      if (e.status() != http::status::not_found) throw;
      throw Invalid("model_id: no model '" + d.model_id + "' in the library", "/model_id");
    }
    if (d.model->net.shape().inputs != 6 && d.model->net.shape().inputs != 9) {
      throw Invalid("model_id: the model has neither 6 nor 9 inputs", "/model_id");
    }
    Await(s.SetController(joints, d));
  } else if (body.contains("gains")) {
    ControllerDesc d;
    d.gains = Decoding([&] { return api::PidGainsFromJson(body["gains"]); });
    Await(s.SetController(joints, d));
  } else {
    // Back to PID with the session preset's gains, joint by joint.
    const auto preset = PresetGains(s.config().preset);
    for (int j : joints) {
      ControllerDesc d;
      d.gains = preset[j];
      Await(s.SetController({j}, d));
    }
  }
  return joints;
}

GaitParams ApplyGait(SessionRunner& s, const json& body) {
  const GaitParams p = Decoding([&] {
    const GaitParams merged = api::GaitParamsFromJson(body, s.Gait());
    const TripodGait check(s.scenario().robot, merged);  // throws when the IK cannot reach
    return merged;
  });
  Await(s.SetGait(p));
  return p;
}

// The WebSocket side of a session: hello, telemetry at the client's rate, events, commands.
class SessionStream : public WsChannel {
 public:
  SessionStream(App& app, Identity who, std::shared_ptr<SessionRunner> runner, double hz)
      : app_(app), who_(std::move(who)), runner_(runner), hz_(hz) {}

  void Open(const std::shared_ptr<WebsocketSession>& ws) override {
    auto runner = runner_.lock();
    if (!runner) return ws->CloseSink("session closed");
    json names = json::array();
    for (int j = 0; j < kJointCount; ++j) names.push_back(JointName(j));
    const json hello = {
        {"type", "hello"},
        {"schema_version", 1},
        {"session", SessionJson(*runner)},
        {"robot",
         {{"joints", names}, {"legs", kLegCount}, {"joint_kinds", {"hip1", "hip2", "knee"}}}},
        {"settings", {{"telemetry_hz", hz_}}}};
    ws->Send(std::make_shared<const std::string>(hello.dump()), false);
    runner->Subscribe(ws, hz_);
  }

  void OnMessage(WebsocketSession& ws, std::string_view text) override {
    json id = nullptr;
    try {
      json msg = json::parse(text, nullptr, false);
      if (msg.is_discarded()) {
        throw ApiError(http::status::bad_request, "invalid_json", "the message is not valid JSON",
                       json::array({{{"path", ""}, {"message", "not valid JSON"}}}));
      }
      if (msg.is_object() && msg.contains("id")) id = msg["id"];
      try {
        api::Validate("ws_client_message", msg);
      } catch (const api::SchemaError& e) {
        throw SchemaFailure(e);
      }
      auto runner = runner_.lock();
      if (!runner) throw NotFound("session");
      runner->Touch();
      const std::string type = msg["type"];
      json ack = {{"type", "ack"}, {"id", id}};
      if (type == "subscribe") {
        hz_ = msg["telemetry_hz"].get<double>();
        runner->SetTelemetryRate(&ws, hz_);
      } else if (type == "control") {
        ApplyControl(*runner, msg);
      } else if (type == "gains") {
        ApplyGains(*runner, msg["joint"], msg["gains"]);
      } else if (type == "controller") {
        ApplyController(app_, who_, *runner, msg["joint"], msg["controller"]);
      } else if (type == "gait") {
        ApplyGait(*runner, msg["gait"]);
      } else if (type == "frames") {
        if (!msg["enabled"].get<bool>()) {
          app_.render->Unwatch(&ws);
        } else {
          if (!app_.render->available()) {
            throw ApiError(http::status::service_unavailable, "unavailable",
                           "this server cannot render frames: " + app_.render->error());
          }
          const FrameSettings settings = Decoding([&] { return FrameSettingsFromJson(msg); });
          app_.render->Watch(runner, ws.shared_from_this(), settings);
        }
      }
      ack["session"] = SessionJson(*runner);
      ws.Send(std::make_shared<const std::string>(ack.dump()), false);
    } catch (const ApiError& e) {
      Reply(ws, id, e);
    } catch (const std::exception& e) {
      Reply(ws, id, ApiError(http::status::bad_request, "bad_request", e.what()));
    }
  }

  void Closed(WebsocketSession& ws) override {
    app_.render->Unwatch(&ws);
    if (auto runner = runner_.lock()) runner->Unsubscribe(&ws);
  }

 private:
  static void Reply(WebsocketSession& ws, const json& id, const ApiError& e) {
    const json msg = {
        {"type", "error"},
        {"id", id},
        {"error", {{"code", e.code()}, {"message", e.what()}, {"details", e.details()}}}};
    ws.Send(std::make_shared<const std::string>(msg.dump()), false);
  }

  App& app_;
  const Identity who_;
  std::weak_ptr<SessionRunner> runner_;  // a deleted session closes its streams
  double hz_;
};

}  // namespace

void AddSessionRoutes(App& app) {
  auto& r = app.router;
  r.Add(http::verb::post, "/api/sessions", [&app](const RequestContext& c) -> Reply {
    const json body = ParseBodyAs(c.req, "session_config", json::object());
    const auto config = Decoding([&] { return api::SessionConfigFromJson(body); });
    auto s = Decoding([&] { return app.sessions->Create(c.who, config); });
    auto res = JsonResponse(c.req, http::status::created, SessionJson(*s));
    res.set(http::field::location, "/api/sessions/" + s->id());
    return res;
  });
  r.Add(http::verb::get, "/api/sessions", [&app](const RequestContext& c) -> Reply {
    json list = json::array();
    for (const auto& s : app.sessions->List(c.who)) list.push_back(SessionJson(*s));
    return JsonResponse(c.req, http::status::ok, {{"sessions", list}});
  });
  r.Add(http::verb::get, "/api/sessions/{id}", [&app](const RequestContext& c) -> Reply {
    return JsonResponse(c.req, http::status::ok,
                        SessionJson(*app.sessions->Get(c.who, c.params[0])));
  });
  r.Add(http::verb::delete_, "/api/sessions/{id}", [&app](const RequestContext& c) -> Reply {
    app.sessions->Delete(c.who, c.params[0]);
    return EmptyResponse(c.req);
  });
  r.Add(http::verb::post, "/api/sessions/{id}/control", [&app](const RequestContext& c) -> Reply {
    auto s = app.sessions->Get(c.who, c.params[0]);
    ApplyControl(*s, ParseBodyAs(c.req, "control"));
    return JsonResponse(c.req, http::status::ok, SessionJson(*s));
  });
  r.Add(http::verb::get, "/api/sessions/{id}/joints", [&app](const RequestContext& c) -> Reply {
    auto s = app.sessions->Get(c.who, c.params[0]);
    return JsonResponse(c.req, http::status::ok, JointsJson(*s, AllJoints()));
  });
  r.Add(http::verb::put, "/api/sessions/{id}/joints/{selector}/gains",
        [&app](const RequestContext& c) -> Reply {
          auto s = app.sessions->Get(c.who, c.params[0]);
          const auto joints = ApplyGains(*s, c.params[1], ParseBodyAs(c.req, "gains"));
          return JsonResponse(c.req, http::status::ok, JointsJson(*s, joints));
        });
  r.Add(http::verb::put, "/api/sessions/{id}/joints/{selector}/controller",
        [&app](const RequestContext& c) -> Reply {
          auto s = app.sessions->Get(c.who, c.params[0]);
          const auto joints =
              ApplyController(app, c.who, *s, c.params[1], ParseBodyAs(c.req, "controller"));
          return JsonResponse(c.req, http::status::ok, JointsJson(*s, joints));
        });
  r.Add(http::verb::get, "/api/sessions/{id}/gait", [&app](const RequestContext& c) -> Reply {
    auto s = app.sessions->Get(c.who, c.params[0]);
    return JsonResponse(c.req, http::status::ok, api::ToJson(s->Gait()));
  });
  r.Add(http::verb::put, "/api/sessions/{id}/gait", [&app](const RequestContext& c) -> Reply {
    auto s = app.sessions->Get(c.who, c.params[0]);
    return JsonResponse(c.req, http::status::ok,
                        api::ToJson(ApplyGait(*s, ParseBodyAs(c.req, "gait"))));
  });
  r.Add(http::verb::get, "/api/sessions/{id}/state", [&app](const RequestContext& c) -> Reply {
    auto s = app.sessions->Get(c.who, c.params[0]);
    return JsonResponse(c.req, http::status::ok, s->TelemetryJson());
  });
  r.Add(http::verb::get, "/api/sessions/{id}/frame.jpg", [&app](const RequestContext& c) -> Reply {
    auto s = app.sessions->Get(c.who, c.params[0]);
    if (!app.render->available()) {
      throw ApiError(http::status::service_unavailable, "unavailable",
                     "this server cannot render frames: " + app.render->error());
    }
    // Query values as in the WebSocket "frames" message: width, height, quality, camera mode.
    json q = json::object();
    for (const char* key : {"width", "height", "quality"}) {
      if (auto v = QueryParam(c.query, key)) {
        char* end = nullptr;
        const long n = std::strtol(v->c_str(), &end, 10);
        if (end == v->c_str() || *end) throw Invalid(std::string(key) + ": not an integer");
        q[key] = n;
      }
    }
    if (auto mode = QueryParam(c.query, "camera")) q["camera"] = {{"mode", *mode}};
    const FrameSettings settings = Decoding([&] { return FrameSettingsFromJson(q); });
    const auto jpeg = app.render->RenderOnce(s, settings);
    return MakeResponse(c.req, http::status::ok, std::string(jpeg.begin(), jpeg.end()),
                        "image/jpeg");
  });
  r.Add(http::verb::get, "/api/sessions/{id}/recording.csv",
        [&app](const RequestContext& c) -> Reply {
          auto s = app.sessions->Get(c.who, c.params[0]);
          auto res = MakeResponse(c.req, http::status::ok, s->RecordingCsv(), "text/csv");
          res.set(http::field::content_disposition,
                  "attachment; filename=\"session-" + s->id() + ".csv\"");
          return res;
        });
}

std::shared_ptr<WsChannel> OpenSessionChannel(App& app, const Identity& who, const std::string& id,
                                              std::string_view query) {
  auto runner = app.sessions->Get(who, id);
  double hz = 20.0;
  if (auto v = QueryParam(query, "telemetry_hz")) {
    char* end = nullptr;
    hz = std::strtod(v->c_str(), &end);
    if (end == v->c_str() || *end != '\0' || !(hz >= 1.0 && hz <= 200.0)) {
      throw Invalid("telemetry_hz: expected a number from 1 to 200, got '" + *v + "'");
    }
  }
  return std::make_shared<SessionStream>(app, who, runner, hz);
}

}  // namespace hexapod::server
