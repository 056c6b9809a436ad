#include "server/http_util.hpp"

#include "api/schema.hpp"

namespace hexapod::server {

using nlohmann::json;

ApiError NotFound(const std::string& what) {
  return ApiError(http::status::not_found, "not_found", what + " not found");
}

ApiError BadRequest(const std::string& message) {
  return ApiError(http::status::bad_request, "bad_request", message);
}

ApiError Invalid(const std::string& message, const std::string& path) {
  return ApiError(http::status::bad_request, "validation_failed", message,
                  json::array({{{"path", path}, {"message", message}}}));
}

ApiError SchemaFailure(const api::SchemaError& error) {
  json details = json::array();
  for (const auto& p : error.problems())
    details.push_back({{"path", p.path}, {"message", p.message}});
  return ApiError(http::status::bad_request, "validation_failed", error.what(), details);
}

Response MakeResponse(const Request& req, http::status status, std::string body,
                      std::string_view content_type) {
  Response res{status, req.version()};
  res.set(http::field::server, "hexapod");
  res.set(http::field::content_type, content_type);
  res.set(http::field::cache_control, "no-store");
  res.keep_alive(req.keep_alive());
  res.body() = std::move(body);
  res.prepare_payload();
  return res;
}

Response JsonResponse(const Request& req, http::status status, const json& body) {
  return MakeResponse(req, status, body.dump(), "application/json");
}

Response ErrorResponse(const Request& req, const ApiError& error) {
  json body = {
      {"error", {{"code", error.code()}, {"message", error.what()}, {"details", error.details()}}}};
  return JsonResponse(req, error.status(), body);
}

Response EmptyResponse(const Request& req) {
  Response res{http::status::no_content, req.version()};
  res.set(http::field::server, "hexapod");
  res.keep_alive(req.keep_alive());
  res.prepare_payload();
  return res;
}

std::optional<std::string> PercentDecode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size()) return std::nullopt;  // '%' needs two hex digits after it
    const int hi = hex(text[i + 1]), lo = hex(text[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    const char c = static_cast<char>(hi * 16 + lo);
    if (c == '\0') return std::nullopt;
    out += c;
    i += 2;
  }
  return out;
}

std::optional<std::string> QueryParam(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const auto amp = query.find('&');
    const auto pair = query.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == key) {
      return eq == std::string_view::npos ? std::string() : PercentDecode(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

json ParseBody(const Request& req, const std::optional<json>& empty_as) {
  if (req.body().empty() && empty_as) return *empty_as;
  const std::string_view type = req[http::field::content_type];
  if (type.substr(0, 16) != "application/json") {
    throw ApiError(http::status::unsupported_media_type, "unsupported_media_type",
                   "send the body as JSON with Content-Type: application/json");
  }
  json body = json::parse(req.body(), nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded()) {
    // Parse again with exceptions only to get the parser's position for the message.
    try {
      const json again = json::parse(req.body());
    } catch (const json::parse_error& e) {
      const std::string message = std::string("the body is not valid JSON: ") + e.what();
      throw ApiError(http::status::bad_request, "invalid_json", message,
                     json::array({{{"path", ""}, {"message", message}}}));
    }
    throw ApiError(http::status::bad_request, "invalid_json", "the body is not valid JSON",
                   json::array({{{"path", ""}, {"message", "not valid JSON"}}}));
  }
  return body;
}

json ParseBodyAs(const Request& req, std::string_view schema, const std::optional<json>& empty_as) {
  json body = ParseBody(req, empty_as);
  try {
    api::Validate(schema, body);
  } catch (const api::SchemaError& e) {
    throw SchemaFailure(e);
  }
  return body;
}

}  // namespace hexapod::server
