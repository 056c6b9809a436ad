#pragma once
// Rendered frames for watchers: one render thread with one OSMesa renderer and one JPEG encoder,
// drawing scene copies that session runners publish, for every client that asked for frames, at
// most at the rate each asked for. Frames go out latest-wins (MessageSink::SendFrame): a slow
// client sees fewer frames, never older ones, and never slows a simulation.
//
// Threads: the render thread owns the renderer and the encoder (OSMesa contexts are per thread);
// every public method may be called from any thread (the watcher list is under mutex_).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <future>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "server/message_sink.hpp"
#include "server/session_runner.hpp"
#include "sim/render/camera.hpp"

namespace hexapod::server {

/// What one client asked for (api/schemas/ws_client_message.json, "frames").
struct FrameSettings {
  double fps = 15.0;  ///< 1–60
  render::FrameSize size{640, 480};
  int quality = 80;  ///< JPEG, 10–95
  render::Camera camera;
};

/// Reads a "frames" message or frame.jpg query values; throws std::invalid_argument naming the
/// field (the schema has checked types and ranges already).
FrameSettings FrameSettingsFromJson(const nlohmann::json& j);

/// The 32-byte header of a binary frame message (docs/api.md), then the JPEG bytes.
std::string FrameMessage(std::uint64_t frame_number, double t_s, render::FrameSize size,
                         const std::uint8_t* jpeg, std::size_t bytes);
inline constexpr std::size_t kFrameHeaderBytes = 32;

class RenderWorker {
 public:
  /// Starts the render thread, which creates its renderer; when OSMesa cannot start, the worker
  /// stays up without frames and available() says why.
  RenderWorker();
  ~RenderWorker();
  RenderWorker(const RenderWorker&) = delete;
  RenderWorker& operator=(const RenderWorker&) = delete;

  /// Whether frames can be rendered; error() says why not.
  bool available() const;
  std::string error() const;

  /// Starts (or changes) frames of `runner` to `sink`.
  void Watch(const std::shared_ptr<SessionRunner>& runner, const std::shared_ptr<MessageSink>& sink,
             const FrameSettings& settings);
  void Unwatch(const MessageSink* sink);
  /// One JPEG of the session now (GET frame.jpg). Throws std::runtime_error when frames are not
  /// available or the render thread does not answer within 10 s.
  std::vector<std::uint8_t> RenderOnce(const std::shared_ptr<SessionRunner>& runner,
                                       const FrameSettings& settings);

  /// Frames rendered so far and the time spent rendering + encoding them (for the benchmark).
  std::int64_t frames() const;

 private:
  using Clock = std::chrono::steady_clock;
  struct Watcher {
    std::weak_ptr<SessionRunner> runner;
    std::weak_ptr<MessageSink> sink;
    const MessageSink* key = nullptr;
    FrameSettings settings;
    Clock::time_point next_due;
    std::uint64_t frame_number = 0;
    std::uint64_t last_scene = 0;  ///< scene version drawn last: a paused session draws once
  };
  struct OneShot {
    render::Scene scene;
    FrameSettings settings;
    std::promise<std::vector<std::uint8_t>> result;
  };

  void Run();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool ready_ = false;
  std::string error_;
  std::vector<Watcher> watchers_;
  std::deque<std::shared_ptr<OneShot>> one_shots_;
  std::int64_t frames_ = 0;
  std::thread thread_;
};

}  // namespace hexapod::server
