// /api/models...: the LCNN model library.

#include <fstream>
#include <sstream>

#include "server/app.hpp"

namespace hexapod::server {

using nlohmann::json;

void AddModelRoutes(App& app) {
  auto& r = app.router;
  r.Add(http::verb::get, "/api/models", [&app](const RequestContext& c) -> Reply {
    json list = json::array();
    for (const auto& m : app.models->List(c.who)) list.push_back(ToJson(m));
    return JsonResponse(c.req, http::status::ok, {{"models", list}});
  });
  r.Add(http::verb::post, "/api/models", [&app](const RequestContext& c) -> Reply {
    const json body = ParseBodyAs(c.req, "model_file");
    std::string name;
    if (auto n = QueryParam(c.query, "name")) {
      if (n->empty() || n->size() > 64) throw Invalid("name: 1 to 64 characters", "");
      name = *n;
    }
    const ModelRow row = app.models->Add(c.who.name, body, "upload", name);
    auto res = JsonResponse(c.req, http::status::created, ToJson(row));
    res.set(http::field::location, "/api/models/" + row.id);
    return res;
  });
  r.Add(http::verb::get, "/api/models/{id}", [&app](const RequestContext& c) -> Reply {
    return JsonResponse(c.req, http::status::ok, ToJson(app.models->Get(c.who, c.params[0])));
  });
  r.Add(http::verb::get, "/api/models/{id}/file", [&app](const RequestContext& c) -> Reply {
    const ModelRow row = app.models->Get(c.who, c.params[0]);
    std::ifstream in(app.models->File(row));
    std::stringstream text;
    text << in.rdbuf();
    auto res = MakeResponse(c.req, http::status::ok, text.str(), "application/json");
    res.set(http::field::content_disposition, "attachment; filename=\"model-" + row.id + ".json\"");
    return res;
  });
  r.Add(http::verb::delete_, "/api/models/{id}", [&app](const RequestContext& c) -> Reply {
    app.models->Delete(c.who, c.params[0]);
    return EmptyResponse(c.req);
  });
}

}  // namespace hexapod::server
