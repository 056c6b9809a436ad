#pragma once
// One WebSocket connection (cf. Beast's chat-multi example), with a bounded send queue: telemetry
// is dropped oldest-first when the client falls behind; other messages are kept in order until
// too many wait, and then the client is disconnected. The simulation never waits for a socket.
//
// Threads: all socket work runs on the connection's strand; Send() may be called from any thread.

#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "server/http_util.hpp"
#include "server/message_sink.hpp"

namespace hexapod::server {

namespace websocket = beast::websocket;
using tcp = boost::asio::ip::tcp;

class WebsocketSession;

/// What a socket is connected to (a session's stream, a job's events). Called on the strand.
class WsChannel {
 public:
  virtual ~WsChannel() = default;
  /// After the handshake: send the greeting, subscribe.
  virtual void Open(const std::shared_ptr<WebsocketSession>& ws) = 0;
  /// One text message from the client (already rate-limited and size-limited).
  virtual void OnMessage(WebsocketSession& ws, std::string_view text) = 0;
  /// The connection ended (either side); unsubscribe.
  virtual void Closed(WebsocketSession& ws) = 0;
};

struct WsLimits {
  std::size_t max_message_bytes = 64 * 1024;
  int max_droppable_queued = 4;  ///< telemetry messages waiting; older ones are dropped
  int max_queued = 1024;         ///< any messages waiting; beyond it the client is too slow
  double commands_per_s = 50.0;  ///< sustained client message rate
  double command_burst = 100.0;  ///< and burst
};

class WebsocketSession : public MessageSink, public std::enable_shared_from_this<WebsocketSession> {
 public:
  WebsocketSession(tcp::socket&& socket, std::shared_ptr<WsChannel> channel, WsLimits limits);
  ~WebsocketSession() override;

  /// Completes the upgrade of `req` and starts reading.
  void Run(Request req);
  void Send(std::shared_ptr<const std::string> text, bool droppable) override;
  void SendFrame(std::shared_ptr<const std::string> bytes) override;
  void CloseSink(const std::string& reason, bool normal = false) override {
    Close(normal ? websocket::close_code::normal : websocket::close_code::going_away, reason);
  }
  /// Closes with a normal or going-away code and a reason; from any thread.
  void Close(websocket::close_code code, std::string reason);

  /// Telemetry messages and frames dropped for this client so far (on its strand).
  std::int64_t dropped() const { return dropped_; }
  std::int64_t frames_dropped() const { return frames_dropped_; }

 private:
  enum class Kind { kMessage, kTelemetry, kFrame };
  struct Outgoing {
    std::shared_ptr<const std::string> text;
    Kind kind;
  };
  void OnAccept(beast::error_code ec);
  void DoRead();
  void OnRead(beast::error_code ec, std::size_t bytes);
  void Enqueue(Outgoing message);
  void DoWrite();
  void OnWrite(beast::error_code ec, std::size_t bytes);
  void StartClose();
  void Finish();
  bool AllowCommand();

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::shared_ptr<WsChannel> channel_;
  const WsLimits limits_;
  std::deque<Outgoing> queue_;
  bool writing_ = false;
  bool open_ = false;
  bool finished_ = false;
  std::optional<websocket::close_reason> close_reason_;
  std::int64_t dropped_ = 0;
  std::int64_t frames_dropped_ = 0;
  double tokens_;
  std::chrono::steady_clock::time_point refill_;
};

}  // namespace hexapod::server
