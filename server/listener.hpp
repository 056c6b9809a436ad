#pragma once
// Accepts connections and starts an HttpSession on its own strand for each.

#include <boost/asio/ip/tcp.hpp>
#include <memory>

#include "server/app.hpp"

namespace hexapod::server {

class Listener : public std::enable_shared_from_this<Listener> {
 public:
  /// Binds and listens; throws std::runtime_error naming the address when it cannot.
  Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint, App& app);
  void Run();
  /// Stops accepting (graceful shutdown); connections already open carry on.
  void Stop();
  unsigned short port() const { return port_; }

 private:
  void DoAccept();
  void OnAccept(beast::error_code ec, boost::asio::ip::tcp::socket socket);

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  App& app_;
  unsigned short port_ = 0;
};

}  // namespace hexapod::server
