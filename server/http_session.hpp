#pragma once
// One HTTP/1.1 connection (cf. Beast's advanced server): read a request within the limits,
// check it, route it, write the reply, repeat while keep-alive; hand WebSocket upgrades over.
//
// Threads: all of it runs on the connection's strand.

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <memory>
#include <optional>

#include "server/app.hpp"

namespace hexapod::server {

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(boost::asio::ip::tcp::socket&& socket, App& app);
  void Run();

 private:
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void Write(Reply reply, const std::string& user);
  void OnWrite(bool keep_alive, beast::error_code ec, std::size_t bytes);
  void Upgrade(const std::string& user_for_log);
  Reply Handle(const Request& req, std::string& user);
  void Close();

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  App& app_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::string remote_;
  // For the access log of the request being answered.
  std::string method_, target_;
  std::chrono::steady_clock::time_point started_;
};

/// Checks what Beast's parser lets through but RFC 9112 answers with 400 (notes/pitfalls.md):
/// a missing or repeated Host on HTTP/1.1, a repeated Content-Length, Transfer-Encoding other
/// than a single "chunked", chunked on HTTP/1.0, both Transfer-Encoding and Content-Length.
/// Returns the problem, or an empty string.
std::string CheckRequest(const Request& req);

}  // namespace hexapod::server
