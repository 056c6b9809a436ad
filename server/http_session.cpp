#include "server/http_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/beast/websocket.hpp>

namespace hexapod::server {

namespace net = boost::asio;
namespace websocket = beast::websocket;

namespace {

// Open to everyone even when tokens are required: the health check of a container, and the
// documents a client needs before it has a token.
bool IsPublic(std::string_view path) {
  return path == "/api/health" || path == "/api/version" || path == "/api/openapi.yaml" ||
         path.substr(0, 5) != "/api/";
}

unsigned StatusOf(const Reply& r) {
  return std::visit([](const auto& m) { return m.result_int(); }, r);
}

}  // namespace

std::string CheckRequest(const Request& req) {
  const auto count = [&](http::field f) {
    return std::distance(req.equal_range(f).first, req.equal_range(f).second);
  };
  if (req.version() == 11 && count(http::field::host) != 1) {
    return "an HTTP/1.1 request needs exactly one Host header";
  }
  if (count(http::field::content_length) > 1) return "repeated Content-Length header";
  const auto te = count(http::field::transfer_encoding);
  if (te > 0) {
    if (req.version() < 11) return "Transfer-Encoding is not allowed on HTTP/1.0";
    if (te > 1 || req[http::field::transfer_encoding] != "chunked") {
      return "the only Transfer-Encoding accepted is a single \"chunked\"";
    }
    if (count(http::field::content_length) > 0) {
      return "Transfer-Encoding and Content-Length together";
    }
  }
  return {};
}

HttpSession::HttpSession(net::ip::tcp::socket&& socket, App& app)
    : stream_(std::move(socket)), app_(app) {
  beast::error_code ec;
  const auto ep = stream_.socket().remote_endpoint(ec);
  remote_ = ec ? "?" : ep.address().to_string();
}

void HttpSession::Run() {
  net::dispatch(stream_.get_executor(),
                beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
}

void HttpSession::DoRead() {
  parser_.emplace();
  parser_->body_limit(app_.config.max_body_bytes);
  parser_->header_limit(static_cast<std::uint32_t>(app_.config.max_header_bytes));
  // One deadline for waiting (keep-alive idle) and reading the whole request: a client that
  // trickles bytes is cut off like one that sends nothing.
  stream_.expires_after(app_.config.read_timeout);
  http::async_read(stream_, buffer_, *parser_,
                   beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
}

void HttpSession::OnRead(beast::error_code ec, std::size_t) {
  if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
      ec == net::error::operation_aborted || ec == net::error::connection_reset) {
    return Close();
  }
  started_ = std::chrono::steady_clock::now();
  if (ec) {
    // Malformed or too large: answer once and close (the stream cannot be trusted to resync).
    Request fake;
    fake.version(11);
    fake.keep_alive(false);
    method_ = "?";
    target_ = "?";
    ApiError error(http::status::bad_request, "bad_request", "malformed request: " + ec.message());
    if (ec == http::error::body_limit) {
      error = ApiError(
          http::status::payload_too_large, "payload_too_large",
          "the body is larger than " + std::to_string(app_.config.max_body_bytes) + " bytes");
    } else if (ec == http::error::header_limit) {
      error = ApiError(
          http::status::request_header_fields_too_large, "bad_request",
          "the headers are larger than " + std::to_string(app_.config.max_header_bytes) + " bytes");
    }
    auto res = ErrorResponse(fake, error);
    res.keep_alive(false);
    return Write(std::move(res), "-");
  }

  const Request& req = parser_->get();
  method_ = std::string(req.method_string());
  target_ = std::string(req.target());
  if (websocket::is_upgrade(req)) return Upgrade("-");
  std::string user = "-";
  Reply reply = Handle(req, user);
  Write(std::move(reply), user);
}

Reply HttpSession::Handle(const Request& req, std::string& user) {
  try {
    if (const auto problem = CheckRequest(req); !problem.empty()) {
      auto res = ErrorResponse(req, ApiError(http::status::bad_request, "bad_request", problem));
      res.keep_alive(false);
      return res;
    }
    if (app_.stopping) {
      auto res = ErrorResponse(req, ApiError(http::status::service_unavailable, "unavailable",
                                             "the server is shutting down"));
      res.keep_alive(false);
      return res;
    }
    const std::string_view target = req.target();
    const auto qmark = target.find('?');
    const std::string_view path = target.substr(0, qmark);
    const std::string_view query =
        qmark == std::string_view::npos ? std::string_view() : target.substr(qmark + 1);

    std::optional<Identity> who = app_.auth.Authenticate(req[http::field::authorization]);
    if (who) user = who->name;
    if (!who && !IsPublic(path)) {
      auto res = ErrorResponse(
          req, ApiError(http::status::unauthorized, "unauthorized",
                        "this server needs a token: send Authorization: Bearer TOKEN"));
      res.set(http::field::www_authenticate, "Bearer");
      return res;
    }
    const Identity anonymous{"anonymous", Role::kStudent};
    const Identity& caller = who ? *who : anonymous;
    if (path.substr(0, 5) != "/api/") {
      if (req.method() != http::verb::get) {
        throw ApiError(http::status::method_not_allowed, "method_not_allowed",
                       "only GET is allowed on dashboard files");
      }
      return ServeStatic(app_, req, path);
    }
    std::vector<std::string> params;
    const Handler& handler = app_.router.Match(req.method(), path, params);
    return handler(RequestContext{req, caller, std::move(params), query});
  } catch (const ApiError& e) {
    return ErrorResponse(req, e);
  } catch (const std::exception& e) {
    // The boundary: a bug or an unexpected failure becomes a 500, never a dead server.
    spdlog::error("event=handler_failed method={} target=\"{}\" error=\"{}\"", method_, target_,
                  e.what());
    return ErrorResponse(req, ApiError(http::status::internal_server_error, "internal",
                                       std::string("internal error: ") + e.what()));
  }
}

void HttpSession::Upgrade(const std::string&) {
  Request req = parser_->release();
  const std::string_view target = req.target();
  const auto qmark = target.find('?');
  const std::string_view path = target.substr(0, qmark);
  const std::string_view query =
      qmark == std::string_view::npos ? std::string_view() : target.substr(qmark + 1);
  std::string user = "-";
  try {
    if (const auto problem = CheckRequest(req); !problem.empty()) {
      throw ApiError(http::status::bad_request, "bad_request", problem);
    }
    // A page from another site must not drive a session through the visitor's browser (a
    // loopback server without tokens trusts whoever connects): its Origin must be this host.
    if (const std::string_view origin = req[http::field::origin]; !origin.empty()) {
      const auto scheme = origin.find("://");
      const std::string_view host =
          scheme == std::string_view::npos ? origin : origin.substr(scheme + 3);
      if (host != req[http::field::host]) {
        throw ApiError(http::status::forbidden, "forbidden",
                       "WebSocket from another origin (" + std::string(origin) + ") refused");
      }
    }
    // Browsers cannot set headers on a WebSocket: the token may come as ?access_token=.
    std::string token(req[http::field::authorization]);
    if (token.empty()) token = QueryParam(query, "access_token").value_or("");
    const auto who = app_.auth.Authenticate(token);
    if (!who) {
      throw ApiError(http::status::unauthorized, "unauthorized",
                     "this server needs a token: ?access_token=TOKEN or Authorization: Bearer");
    }
    user = who->name;
    auto channel = OpenChannel(app_, *who, path, query);
    spdlog::info("access remote={} user={} method=GET target=\"{}\" status=101", remote_, user,
                 std::string(path));
    stream_.expires_never();  // the WebSocket has its own timeouts
    std::make_shared<WebsocketSession>(stream_.release_socket(), std::move(channel), WsLimits{})
        ->Run(std::move(req));
  } catch (const ApiError& e) {
    auto res = ErrorResponse(req, e);
    res.keep_alive(false);
    Write(std::move(res), user);
  } catch (const std::exception& e) {
    auto res = ErrorResponse(req, ApiError(http::status::internal_server_error, "internal",
                                           std::string("internal error: ") + e.what()));
    res.keep_alive(false);
    Write(std::move(res), user);
  }
}

void HttpSession::Write(Reply reply, const std::string& user) {
  const unsigned status = StatusOf(reply);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - started_)
          .count();
  spdlog::info("access remote={} user={} method={} target=\"{}\" status={} ms={:.2f}", remote_,
               user, method_, target_, status, ms);
  std::visit(
      [this](auto&& res) {
        using Message = std::decay_t<decltype(res)>;
        const bool keep_alive = res.keep_alive();
        auto msg = std::make_shared<Message>(std::move(res));
        http::async_write(
            stream_, *msg,
            [self = shared_from_this(), msg, keep_alive](beast::error_code ec, std::size_t n) {
              self->OnWrite(keep_alive, ec, n);
            });
      },
      std::move(reply));
}

void HttpSession::OnWrite(bool keep_alive, beast::error_code ec, std::size_t) {
  if (ec) return Close();
  if (!keep_alive) return Close();
  DoRead();
}

void HttpSession::Close() {
  beast::error_code ec;
  stream_.socket().shutdown(net::ip::tcp::socket::shutdown_send, ec);
}

}  // namespace hexapod::server
