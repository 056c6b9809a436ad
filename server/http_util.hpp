#pragma once
// HTTP vocabulary of the server: Beast aliases, the API error type and response builders.

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "api/schema.hpp"

namespace hexapod::server {

namespace beast = boost::beast;
namespace http = beast::http;

using Request = http::request<http::string_body>;
using Response = http::response<http::string_body>;

/// An error meant for the client: status, a stable machine code (api/openapi.yaml lists them), a
/// message for people and optional details (e.g. schema problems). Thrown by handlers, turned
/// into {"error": {"code", "message", "details"}} at the boundary.
class ApiError : public std::runtime_error {
 public:
  ApiError(http::status status, std::string code, const std::string& message,
           nlohmann::json details = nullptr)
      : std::runtime_error(message),
        status_(status),
        code_(std::move(code)),
        details_(std::move(details)) {}
  http::status status() const { return status_; }
  const std::string& code() const { return code_; }
  const nlohmann::json& details() const { return details_; }

 private:
  http::status status_;
  std::string code_;
  nlohmann::json details_;
};

ApiError NotFound(const std::string& what);
ApiError BadRequest(const std::string& message);
/// 400 validation_failed with details [{path, message}] (`path` a JSON pointer, "" the root).
ApiError Invalid(const std::string& message, const std::string& path = "");

/// A response with the request's version and keep-alive.
Response MakeResponse(const Request& req, http::status status, std::string body,
                      std::string_view content_type);
Response JsonResponse(const Request& req, http::status status, const nlohmann::json& body);
Response ErrorResponse(const Request& req, const ApiError& error);
/// 204 No Content.
Response EmptyResponse(const Request& req);

/// Decodes %XX escapes (and nothing else: '+' stays '+'); nullopt for a malformed escape or a NUL.
std::optional<std::string> PercentDecode(std::string_view text);
/// The value of `key` in a query string "a=1&b=2" (percent-decoded), or nullopt.
std::optional<std::string> QueryParam(std::string_view query, std::string_view key);

/// Parses a JSON body; throws ApiError 415 unless the Content-Type is application/json (a
/// cross-site form cannot send that without a preflight), 400 invalid_json naming the position.
/// An empty body reads as `empty_as` when given (e.g. {} for "all defaults"), else is invalid.
nlohmann::json ParseBody(const Request& req,
                         const std::optional<nlohmann::json>& empty_as = std::nullopt);
/// Parses and validates a body against api/schemas/SCHEMA.json; throws ApiError 400
/// validation_failed with the schema problems as details.
nlohmann::json ParseBodyAs(const Request& req, std::string_view schema,
                           const std::optional<nlohmann::json>& empty_as = std::nullopt);
/// 400 validation_failed with the schema's problems as details [{path, message}].
ApiError SchemaFailure(const api::SchemaError& error);

}  // namespace hexapod::server
