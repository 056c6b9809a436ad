#pragma once
// Where simulation and job threads hand messages to a connected client, without waiting for it.

#include <memory>
#include <string>

namespace hexapod::server {

class MessageSink {
 public:
  virtual ~MessageSink() = default;
  /// Queues a text message; returns at once from any thread. `droppable` messages (telemetry)
  /// may be discarded, oldest first, when the client falls behind; others are kept in order (a
  /// client that falls too far behind on those is disconnected).
  virtual void Send(std::shared_ptr<const std::string> text, bool droppable) = 0;
  /// Queues a binary frame, replacing any frame still waiting (latest-wins); any thread.
  virtual void SendFrame(std::shared_ptr<const std::string> bytes) = 0;
  /// Ends the connection after what is queued; any thread. `normal`: the stream is complete
  /// (a finished job); otherwise the thing watched went away.
  virtual void CloseSink(const std::string& reason, bool normal = false) = 0;
};

}  // namespace hexapod::server
