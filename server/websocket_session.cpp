#include "server/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>

namespace hexapod::server {

namespace net = boost::asio;

WebsocketSession::WebsocketSession(tcp::socket&& socket, std::shared_ptr<WsChannel> channel,
                                   WsLimits limits)
    : ws_(std::move(socket)),
      channel_(std::move(channel)),
      limits_(limits),
      tokens_(limits.command_burst),
      refill_(std::chrono::steady_clock::now()) {}

WebsocketSession::~WebsocketSession() = default;

void WebsocketSession::Run(Request req) {
  // Beast's suggested server timeouts: ping an idle peer, give up on one that stays silent.
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.set_option(websocket::stream_base::decorator(
      [](websocket::response_type& res) { res.set(http::field::server, "hexapod"); }));
  ws_.read_message_max(limits_.max_message_bytes);
  ws_.async_accept(req, beast::bind_front_handler(&WebsocketSession::OnAccept, shared_from_this()));
}

void WebsocketSession::OnAccept(beast::error_code ec) {
  if (ec) {
    spdlog::debug("event=ws_accept_failed error=\"{}\"", ec.message());
    return;
  }
  open_ = true;
  channel_->Open(shared_from_this());
  DoRead();
}

void WebsocketSession::DoRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&WebsocketSession::OnRead, shared_from_this()));
}

bool WebsocketSession::AllowCommand() {
  // Token bucket: sustained commands_per_s with bursts up to command_burst.
  const auto now = std::chrono::steady_clock::now();
  tokens_ = std::min(
      limits_.command_burst,
      tokens_ + std::chrono::duration<double>(now - refill_).count() * limits_.commands_per_s);
  refill_ = now;
  if (tokens_ < 1.0) return false;
  tokens_ -= 1.0;
  return true;
}

void WebsocketSession::OnRead(beast::error_code ec, std::size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      Close(websocket::close_code::too_big,
            "message larger than " + std::to_string(limits_.max_message_bytes) + " bytes");
    }
    Finish();
    return;
  }
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  if (!ws_.got_text()) {
    Send(
        std::make_shared<const std::string>(
            R"({"type":"error","error":{"code":"bad_request","message":"binary messages are not accepted; send JSON text","details":null}})"),
        false);
  } else if (!AllowCommand()) {
    Send(
        std::make_shared<const std::string>(
            R"({"type":"error","error":{"code":"too_many_requests","message":"more than 50 commands per second; this one was ignored","details":null}})"),
        false);
  } else {
    channel_->OnMessage(*this, text);
  }
  DoRead();
}

void WebsocketSession::Send(std::shared_ptr<const std::string> text, bool droppable) {
  net::post(ws_.get_executor(), [self = shared_from_this(), text = std::move(text), droppable] {
    self->Enqueue({text, droppable ? Kind::kTelemetry : Kind::kMessage});
  });
}

void WebsocketSession::SendFrame(std::shared_ptr<const std::string> bytes) {
  net::post(ws_.get_executor(), [self = shared_from_this(), bytes = std::move(bytes)] {
    self->Enqueue({bytes, Kind::kFrame});
  });
}

void WebsocketSession::Enqueue(Outgoing message) {
  if (!open_ || finished_) return;
  const auto waiting = queue_.begin() + (writing_ ? 1 : 0);  // the one being written stays
  if (message.kind == Kind::kFrame) {
    // Latest wins: a frame still waiting is replaced by the newer one.
    const auto it = std::find_if(waiting, queue_.end(),
                                 [](const Outgoing& m) { return m.kind == Kind::kFrame; });
    if (it != queue_.end()) {
      queue_.erase(it);
      ++frames_dropped_;
    }
  } else if (message.kind == Kind::kTelemetry) {
    // Keep at most max_droppable_queued telemetry messages: drop the oldest one not being sent.
    int count = 0;
    for (auto m = waiting; m != queue_.end(); ++m) count += m->kind == Kind::kTelemetry;
    if (count >= limits_.max_droppable_queued) {
      const auto it = std::find_if(waiting, queue_.end(),
                                   [](const Outgoing& m) { return m.kind == Kind::kTelemetry; });
      if (it != queue_.end()) {
        queue_.erase(it);
        ++dropped_;
      }
    }
  } else if (static_cast<int>(queue_.size()) >= limits_.max_queued) {
    spdlog::warn("event=ws_too_slow queued={}", queue_.size());
    queue_.erase(queue_.begin() + (writing_ ? 1 : 0), queue_.end());
    Close(websocket::close_code::policy_error, "client too slow: send queue full");
    return;
  }
  queue_.push_back(std::move(message));
  if (!writing_) DoWrite();
}

void WebsocketSession::DoWrite() {
  writing_ = true;
  ws_.binary(queue_.front().kind == Kind::kFrame);
  ws_.async_write(net::buffer(*queue_.front().text),
                  beast::bind_front_handler(&WebsocketSession::OnWrite, shared_from_this()));
}

void WebsocketSession::OnWrite(beast::error_code ec, std::size_t) {
  writing_ = false;
  if (ec) {
    Finish();
    return;
  }
  queue_.pop_front();
  if (!queue_.empty()) {
    DoWrite();
  } else if (close_reason_) {
    StartClose();  // what was queued before the close has been sent
  }
}

void WebsocketSession::StartClose() {
  // A close frame is a write: it waits for the queued messages, never overlaps one.
  ws_.async_close(*close_reason_,
                  [self = shared_from_this()](beast::error_code) { self->Finish(); });
}

void WebsocketSession::Close(websocket::close_code code, std::string reason) {
  net::dispatch(ws_.get_executor(), [self = shared_from_this(), code, reason = std::move(reason)] {
    if (!self->open_ || self->finished_ || self->close_reason_) return;
    self->open_ = false;
    self->close_reason_ = websocket::close_reason(code, reason);
    if (!self->writing_) self->StartClose();
  });
}

void WebsocketSession::Finish() {
  if (finished_) return;
  finished_ = true;
  open_ = false;
  queue_.clear();
  channel_->Closed(*this);
}

}  // namespace hexapod::server
