#pragma once
// One live session: a Simulation stepped on its own thread, paced to the wall clock, steered by
// commands from any thread and watched by any number of WebSocket clients.
//
// Threads: the runner's thread owns the Simulation, the recorder and the subscriber list's
// delivery times; every public method may be called from any thread. Commands go into a mailbox
// applied at the start of the next step; what callers read back (status, controller table, gait,
// snapshot, recording) is published by the runner under `mutex_` and copied out.

#include <array>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "api/session_codec.hpp"
#include "server/message_sink.hpp"
#include "sim/engine/telemetry.hpp"
#include "sim/learn/lcnn.hpp"
#include "sim/render/scene.hpp"

namespace hexapod::server {

/// A joint's controller as the API describes it.
struct ControllerDesc {
  std::string kind = "pid";  ///< "pid" or "lcnn"
  PidGains gains;            ///< pid
  std::string model_id;      ///< lcnn
  std::shared_ptr<const LcnnModel> model;
};

struct SessionStatus {
  std::string status;  ///< "running", "paused" or "diverged"
  std::optional<double> speed;
  double time_s = 0.0;
  std::int64_t steps = 0;
  bool fallen = false;
  std::optional<Divergence> divergence;
  int watchers = 0;
};

class SessionRunner {
 public:
  /// Builds the simulation (throws api::CodecError for a bad scenario) and starts the thread.
  SessionRunner(std::string id, std::string owner, std::string name, api::SessionConfig config,
                std::int64_t created_ms);
  /// Stops and joins the thread and closes the watchers' streams (code 1001). Only a Close()d
  /// session told them it is gone: a server that stops keeps its sessions for the next start.
  ~SessionRunner();
  /// Tells every watcher the session is gone: a "closed" event with `reason` ("deleted" or
  /// "expired") and, when not empty, `by` (who deleted it).
  void Close(std::string_view reason, std::string_view by = {});
  SessionRunner(const SessionRunner&) = delete;
  SessionRunner& operator=(const SessionRunner&) = delete;

  const std::string& id() const { return id_; }
  const std::string& owner() const { return owner_; }
  const std::string& name() const { return name_; }
  const api::SessionConfig& config() const { return config_; }
  const Scenario& scenario() const { return scenario_; }
  std::int64_t created_ms() const { return created_ms_; }

  // --- commands (validated by the caller; take effect at the next step boundary) ---
  // Each returns a future that becomes ready once the runner has applied it (Step: once the
  // steps have run), for callers that answer with the state after the command.
  std::future<void> Play();
  std::future<void> Pause();
  /// Pauses, then runs `n` more steps (single-stepping).
  std::future<void> Step(int n);
  /// Back to the start pose at t = 0, keeping the controllers, gains and gait set since; a
  /// diverged session comes back paused.
  std::future<void> Reset();
  std::future<void> SetSpeed(std::optional<double> speed);
  std::future<void> SetController(const std::vector<int>& joints, const ControllerDesc& desc);
  std::future<void> SetGait(const GaitParams& params);

  // --- reads ---
  SessionStatus Status() const;
  std::array<ControllerDesc, kJointCount> Controllers() const;
  GaitParams Gait() const;
  TelemetrySnapshot Snapshot() const;
  /// The telemetry message of the latest step (api::ToJson plus when it was taken, wall_ms).
  nlohmann::json TelemetryJson() const;
  /// The recorder's CSV (docs/data.md columns) over the last config().recording_s seconds.
  std::string RecordingCsv() const;

  // --- scenes for rendered frames (RenderWorker) ---
  /// +1 when a client starts frames, −1 when it stops: scenes are extracted only while wanted.
  void AddSceneWatcher(int delta);
  /// The latest scene and its version (a new one at most every 1/60 s of wall time while
  /// watched); false before the first.
  bool LatestScene(render::Scene& scene, std::uint64_t& version) const;
  /// A scene of the current step, made by the runner at its next step boundary (works paused).
  std::future<render::Scene> CaptureScene();

  // --- watchers ---
  /// Starts telemetry at `hz` (1–200) to the sink; it also gets every event.
  void Subscribe(const std::shared_ptr<MessageSink>& sink, double hz);
  void SetTelemetryRate(const MessageSink* sink, double hz);
  void Unsubscribe(const MessageSink* sink);
  /// Milliseconds (NowMs) of the last command, read or watcher; idle sessions expire.
  std::int64_t last_active_ms() const;
  void Touch();

 private:
  using Command = std::function<void()>;  // runs on the runner thread
  struct Subscriber {
    std::weak_ptr<MessageSink> sink;
    const MessageSink* key;
    double period_s;
    std::chrono::steady_clock::time_point next_due;
    std::uint64_t last_version = 0;  ///< snapshot sent last: only newer ones go out
  };

  std::future<void> Post(Command command);
  void FinishSteps();  // wakes Step() callers
  void Run();
  void Rebuild();  // (re)creates the simulation with the current controllers and gait
  void StepOnce();
  void Publish(bool force_telemetry);
  void Emit(nlohmann::json event);  // to every watcher, never dropped
  void Reanchor();

  const std::string id_, owner_, name_;
  const api::SessionConfig config_;
  const Scenario scenario_;
  const std::int64_t created_ms_;

  // Runner thread only.
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<LiveMeter> meter_;
  std::unique_ptr<render::SceneSource> scenes_;
  std::chrono::steady_clock::time_point next_scene_{};
  std::array<LegPhase, kLegCount> last_phase_{};
  bool was_walking_ = false;
  bool reported_fall_ = false, reported_divergence_ = false;
  std::chrono::steady_clock::time_point anchor_wall_;
  double anchor_sim_s_ = 0.0;
  struct Recording;
  std::unique_ptr<Recording> recording_;

  // Shared, under mutex_.
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::vector<Command> mailbox_;
  bool stop_ = false;
  bool closed_ = false;  // Close() was called
  bool paused_;
  std::optional<double> speed_;
  int pending_steps_ = 0;
  std::array<ControllerDesc, kJointCount> controllers_;
  GaitParams gait_;
  TelemetrySnapshot snapshot_;
  std::uint64_t snapshot_version_ = 1;
  double snapshot_wall_ms_ = 0.0;
  std::vector<std::promise<void>> step_waiters_;
  int scene_watchers_ = 0;
  render::Scene scene_;
  std::uint64_t scene_version_ = 0;
  SessionStatus status_;
  std::vector<Subscriber> subscribers_;
  std::int64_t last_active_ms_;

  std::thread thread_;  // last: starts after everything above exists
};

}  // namespace hexapod::server
