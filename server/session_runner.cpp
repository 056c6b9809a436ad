#include "server/session_runner.hpp"

#include <cmath>
#include <future>
#include <ostream>
#include <streambuf>

#include "server/store.hpp"
#include "sim/control/lcnn_controller.hpp"
#include "sim/engine/recorder.hpp"

namespace hexapod::server {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {
// Steps run back to back at "max" speed before the runner looks at its mailbox again.
constexpr int kMaxSpeedBatch = 20;
// Further behind the wall clock than this (simulated seconds), the runner gives up catching up
// and re-anchors: an overloaded machine slows sessions down instead of bursting.
constexpr double kMaxLag_s = 0.25;
// Rows the recorder buffers before they become visible to RecordingCsv().
constexpr int kRowsPerChunk = 50;

json Event(std::string_view name, double t_s) {
  return {{"type", "event"}, {"event", name}, {"t_s", t_s}};
}
}  // namespace

// The recording: CSV text in chunks of kRowsPerChunk rows, the oldest dropped beyond the window.
struct SessionRunner::Recording {
  class Buffer : public std::streambuf {
   public:
    std::string text;

   protected:
    int_type overflow(int_type c) override {
      if (c != traits_type::eof()) text.push_back(static_cast<char>(c));
      return c;
    }
    std::streamsize xsputn(const char* s, std::streamsize n) override {
      text.append(s, static_cast<std::size_t>(n));
      return n;
    }
  };

  explicit Recording(double window) : window_s(window) {
    recorder.Flush();
    header = std::move(buffer.text);
    buffer.text.clear();
  }
  void Add(const Simulation& sim) {
    recorder.Record(sim);
    if (++rows % kRowsPerChunk != 0) return;
    recorder.Flush();
    std::lock_guard lock(mutex);
    chunks.emplace_back(sim.time_s(), std::move(buffer.text));
    buffer.text.clear();
    while (!chunks.empty() && chunks.front().first < sim.time_s() - window_s) chunks.pop_front();
  }
  std::string Csv() const {
    std::lock_guard lock(mutex);
    std::string csv = header;
    for (const auto& [t, text] : chunks) csv += text;
    return csv;
  }

  const double window_s;
  Buffer buffer;  // runner thread
  std::ostream out{&buffer};
  CsvRecorder recorder{out};
  std::int64_t rows = 0;
  std::string header;
  mutable std::mutex mutex;  // guards chunks
  std::deque<std::pair<double, std::string>> chunks;
};

SessionRunner::SessionRunner(std::string id, std::string owner, std::string name,
                             api::SessionConfig config, std::int64_t created_ms)
    : id_(std::move(id)),
      owner_(std::move(owner)),
      name_(std::move(name)),
      config_(std::move(config)),
      scenario_(api::ScenarioFor(config_)),
      created_ms_(created_ms),
      paused_(config_.paused),
      speed_(config_.speed),
      gait_(scenario_.gait),
      last_active_ms_(NowMs()) {
  const auto gains = PresetGains(scenario_.preset);
  for (int j = 0; j < kJointCount; ++j) controllers_[j].gains = gains[j];
  // ODE wants each world built on the thread that steps it, so the thread builds the first
  // simulation and hands any construction error back here.
  std::promise<void> ready;
  auto started = ready.get_future();
  thread_ = std::thread([this, &ready] {
    try {
      Rebuild();
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    ready.set_value();
    Run();
  });
  try {
    started.get();
  } catch (...) {
    thread_.join();
    throw;
  }
}

SessionRunner::~SessionRunner() {
  std::vector<std::shared_ptr<MessageSink>> sinks;
  bool closed = false;
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    closed = closed_;
    for (const auto& s : subscribers_) {
      if (auto p = s.sink.lock()) sinks.push_back(std::move(p));
    }
  }
  for (const auto& s : sinks) s->CloseSink(closed ? "session closed" : "server stopping");
  wake_.notify_all();
  thread_.join();
  FinishSteps();
}

void SessionRunner::Close(std::string_view reason, std::string_view by) {
  {
    std::lock_guard lock(mutex_);
    if (closed_) return;
    closed_ = true;
  }
  json event = Event("closed", Status().time_s);
  event["reason"] = reason;
  if (!by.empty()) event["by"] = by;
  Emit(std::move(event));
}

std::future<void> SessionRunner::Post(Command command) {
  auto done = std::make_shared<std::promise<void>>();
  auto future = done->get_future();
  {
    std::lock_guard lock(mutex_);
    mailbox_.push_back([command = std::move(command), done] {
      command();
      done->set_value();
    });
    last_active_ms_ = NowMs();
  }
  wake_.notify_all();
  return future;
}

void SessionRunner::FinishSteps() {
  std::vector<std::promise<void>> waiters;
  {
    std::lock_guard lock(mutex_);
    waiters.swap(step_waiters_);
  }
  for (auto& w : waiters) w.set_value();
}

std::future<void> SessionRunner::Play() {
  return Post([this] {
    {
      std::lock_guard lock(mutex_);
      paused_ = false;
    }
    Reanchor();
    Emit(Event("play", sim_->time_s()));
  });
}

std::future<void> SessionRunner::Pause() {
  return Post([this] {
    {
      std::lock_guard lock(mutex_);
      paused_ = true;
      pending_steps_ = 0;
    }
    FinishSteps();
    Emit(Event("pause", sim_->time_s()));
  });
}

std::future<void> SessionRunner::Step(int n) {
  std::promise<void> done;
  auto future = done.get_future();
  {
    std::lock_guard lock(mutex_);
    step_waiters_.push_back(std::move(done));
  }
  Post([this, n] {
    std::lock_guard lock(mutex_);
    paused_ = true;
    pending_steps_ += n;
  });
  return future;
}

std::future<void> SessionRunner::Reset() {
  return Post([this] {
    if (sim_->divergence()) {
      std::lock_guard lock(mutex_);
      paused_ = true;
    }
    Rebuild();
    Reanchor();
    Emit(Event("reset", 0.0));
    Publish(true);
  });
}

std::future<void> SessionRunner::SetSpeed(std::optional<double> speed) {
  return Post([this, speed] {
    {
      std::lock_guard lock(mutex_);
      speed_ = speed;
    }
    Reanchor();
    auto e = Event("speed", sim_->time_s());
    e["speed"] = api::SpeedToJson(speed);
    Emit(std::move(e));
  });
}

std::future<void> SessionRunner::SetController(const std::vector<int>& joints,
                                               const ControllerDesc& desc) {
  {
    // The table answers reads at once; the simulation switches at its next step boundary.
    std::lock_guard lock(mutex_);
    for (int j : joints) controllers_[j] = desc;
  }
  return Post([this, joints, desc] {
    for (int j : joints) {
      if (desc.kind == "lcnn") {
        sim_->controllers().RequestSwap(j, std::make_unique<LcnnController>(*desc.model));
      } else {
        sim_->controllers().RequestGains(j, desc.gains);
      }
    }
    auto e = Event(desc.kind == "lcnn" ? "controller_swap" : "gains", sim_->time_s());
    json names = json::array();
    for (int j : joints) names.push_back(JointName(j));
    e["joints"] = names;
    e["controller"] = desc.kind;
    if (desc.kind == "lcnn") {
      e["model_id"] = desc.model_id;
    } else {
      e["gains"] = api::ToJson(desc.gains);
    }
    Emit(std::move(e));
  });
}

std::future<void> SessionRunner::SetGait(const GaitParams& params) {
  {
    std::lock_guard lock(mutex_);
    gait_ = params;
  }
  return Post([this, params] {
    sim_->gait().SetParams(params);
    auto e = Event("gait", sim_->time_s());
    e["gait"] = api::ToJson(params);
    Emit(std::move(e));
  });
}

SessionStatus SessionRunner::Status() const {
  std::lock_guard lock(mutex_);
  SessionStatus s = status_;
  s.speed = speed_;
  s.watchers = static_cast<int>(subscribers_.size());
  if (!s.divergence) s.status = paused_ ? "paused" : "running";
  return s;
}

std::array<ControllerDesc, kJointCount> SessionRunner::Controllers() const {
  std::lock_guard lock(mutex_);
  return controllers_;
}

GaitParams SessionRunner::Gait() const {
  std::lock_guard lock(mutex_);
  return gait_;
}

TelemetrySnapshot SessionRunner::Snapshot() const {
  std::lock_guard lock(mutex_);
  return snapshot_;
}

namespace {
double WallMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
json WithWallTime(const TelemetrySnapshot& snap, double wall_ms) {
  json j = api::ToJson(snap);
  j["wall_ms"] = std::round(wall_ms * 1000.0) / 1000.0;
  return j;
}
}  // namespace

json SessionRunner::TelemetryJson() const {
  TelemetrySnapshot snap;
  double wall_ms;
  {
    std::lock_guard lock(mutex_);
    snap = snapshot_;
    wall_ms = snapshot_wall_ms_;
  }
  return WithWallTime(snap, wall_ms);
}

std::string SessionRunner::RecordingCsv() const {
  // recording_ is replaced only on the runner thread during Reset; take its text under mutex_.
  std::lock_guard lock(mutex_);
  return recording_ ? recording_->Csv() : std::string();
}

void SessionRunner::AddSceneWatcher(int delta) {
  {
    std::lock_guard lock(mutex_);
    scene_watchers_ = std::max(0, scene_watchers_ + delta);
  }
  // A new watcher of a paused session still deserves a first picture.
  if (delta > 0) {
    Post([this] {
      render::Scene scene = scenes_->Extract(*sim_);
      std::lock_guard lock(mutex_);
      scene_ = std::move(scene);
      ++scene_version_;
    });
  }
}

bool SessionRunner::LatestScene(render::Scene& scene, std::uint64_t& version) const {
  std::lock_guard lock(mutex_);
  if (scene_version_ == 0) return false;
  scene = scene_;
  version = scene_version_;
  return true;
}

std::future<render::Scene> SessionRunner::CaptureScene() {
  auto promise = std::make_shared<std::promise<render::Scene>>();
  auto future = promise->get_future();
  Post([this, promise] { promise->set_value(scenes_->Extract(*sim_)); });
  return future;
}

void SessionRunner::Subscribe(const std::shared_ptr<MessageSink>& sink, double hz) {
  {
    std::lock_guard lock(mutex_);
    subscribers_.push_back({sink, sink.get(), 1.0 / hz, Clock::now()});
    last_active_ms_ = NowMs();
  }
  wake_.notify_all();
}

void SessionRunner::SetTelemetryRate(const MessageSink* sink, double hz) {
  std::lock_guard lock(mutex_);
  for (auto& s : subscribers_) {
    if (s.key == sink) s.period_s = 1.0 / hz;
  }
}

void SessionRunner::Unsubscribe(const MessageSink* sink) {
  std::lock_guard lock(mutex_);
  std::erase_if(subscribers_, [sink](const Subscriber& s) { return s.key == sink; });
  last_active_ms_ = NowMs();
}

std::int64_t SessionRunner::last_active_ms() const {
  std::lock_guard lock(mutex_);
  return subscribers_.empty() ? last_active_ms_ : NowMs();
}

void SessionRunner::Touch() {
  std::lock_guard lock(mutex_);
  last_active_ms_ = NowMs();
}

void SessionRunner::Rebuild() {
  Scenario scenario = scenario_;
  std::array<ControllerDesc, kJointCount> controllers;
  {
    std::lock_guard lock(mutex_);
    scenario.gait = gait_;
    controllers = controllers_;
  }
  auto sim = std::make_unique<Simulation>(scenario);
  for (int j = 0; j < kJointCount; ++j) {
    if (controllers[j].kind == "lcnn") {
      sim->controllers().RequestSwap(j, std::make_unique<LcnnController>(*controllers[j].model));
    } else {
      sim->controllers().RequestGains(j, controllers[j].gains);
    }
  }
  sim_ = std::move(sim);
  meter_ = std::make_unique<LiveMeter>(scenario_);
  scenes_ = std::make_unique<render::SceneSource>(*sim_);
  last_phase_.fill(LegPhase::kStance);
  was_walking_ = false;
  reported_fall_ = reported_divergence_ = false;
  auto recording =
      config_.recording_s > 0 ? std::make_unique<Recording>(config_.recording_s) : nullptr;
  std::lock_guard lock(mutex_);
  recording_ = std::move(recording);
  status_ = {};
  if (scene_watchers_ > 0) {
    scene_ = scenes_->Extract(*sim_);
    ++scene_version_;
  }
  snapshot_ = TakeSnapshot(*sim_, meter_->metrics());
  snapshot_wall_ms_ = WallMs();
  ++snapshot_version_;
}

void SessionRunner::Reanchor() {
  anchor_wall_ = Clock::now();
  anchor_sim_s_ = sim_->time_s();
}

void SessionRunner::StepOnce() {
  if (!sim_->Step()) return;
  meter_->Add(*sim_);
  if (recording_) recording_->Add(*sim_);
  scenes_->Observe(*sim_);
  const double t = sim_->time_s();
  // Events: phase changes, the first fall, divergence.
  if (sim_->walking()) {
    for (int leg = 0; leg < kLegCount; ++leg) {
      const LegPhase p = sim_->phase(leg);
      if (p != last_phase_[leg] || !was_walking_) {
        auto e = Event("phase", t);
        e["leg"] = leg;
        e["phase"] = LegPhaseName(p);
        Emit(std::move(e));
        last_phase_[leg] = p;
      }
    }
    was_walking_ = true;
  }
  const auto& m = meter_->metrics();
  if (m.fallen && !reported_fall_) {
    reported_fall_ = true;
    Emit(Event("fall", t));
  }
  // A scene for the render thread, only while someone watches frames, at most 60 per second.
  bool want_scene;
  {
    std::lock_guard lock(mutex_);
    want_scene = scene_watchers_ > 0 && Clock::now() >= next_scene_;
  }
  std::optional<render::Scene> scene;
  if (want_scene) {
    scene = scenes_->Extract(*sim_);
    next_scene_ = Clock::now() + std::chrono::microseconds(16'667);
  }
  std::lock_guard lock(mutex_);
  if (scene) {
    scene_ = std::move(*scene);
    ++scene_version_;
  }
  status_.time_s = t;
  status_.steps = sim_->steps();
  status_.fallen = m.fallen;
  snapshot_ = TakeSnapshot(*sim_, m);
  snapshot_wall_ms_ = WallMs();
  ++snapshot_version_;
}

void SessionRunner::Emit(json event) {
  std::vector<std::shared_ptr<MessageSink>> sinks;
  {
    std::lock_guard lock(mutex_);
    for (const auto& s : subscribers_) {
      if (auto p = s.sink.lock()) sinks.push_back(std::move(p));
    }
  }
  if (sinks.empty()) return;
  auto text = std::make_shared<const std::string>(event.dump());
  for (const auto& s : sinks) s->Send(text, false);
}

void SessionRunner::Publish(bool force) {
  std::vector<std::shared_ptr<MessageSink>> due;
  TelemetrySnapshot snap;
  double wall_ms;
  {
    std::lock_guard lock(mutex_);
    const auto now = Clock::now();
    for (auto& s : subscribers_) {
      // Only news: a paused session sends nothing until it steps again.
      if (s.last_version == snapshot_version_ || (!force && now < s.next_due)) continue;
      auto p = s.sink.lock();
      if (!p) continue;
      due.push_back(std::move(p));
      // Keep the rate without bursts after a stall: never schedule into the past.
      const auto period =
          std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s.period_s));
      s.next_due = std::max(s.next_due + period, now);
      s.last_version = snapshot_version_;
    }
    if (due.empty()) return;
    snap = snapshot_;
    wall_ms = snapshot_wall_ms_;
  }
  auto text = std::make_shared<const std::string>(WithWallTime(snap, wall_ms).dump());
  for (const auto& s : due) s->Send(text, true);
}

void SessionRunner::Run() {
  Reanchor();
  std::vector<Command> commands;
  std::unique_lock lock(mutex_);
  while (!stop_) {
    // 1. Commands, in the order they came, between two steps.
    if (!mailbox_.empty()) {
      commands.swap(mailbox_);
      lock.unlock();
      for (auto& c : commands) c();
      commands.clear();
      lock.lock();
      continue;
    }
    const bool diverged = sim_->divergence().has_value();
    if (diverged && !reported_divergence_) {
      reported_divergence_ = true;
      pending_steps_ = 0;
      status_.divergence = sim_->divergence();
      status_.status = "diverged";
      lock.unlock();
      auto e = Event("diverged", sim_->divergence()->t_s);
      e["reason"] = sim_->divergence()->reason;
      Emit(std::move(e));
      FinishSteps();
      lock.lock();
      continue;
    }
    // 2. Nothing to simulate: sleep until a command, a watcher or the stop arrives. Paused
    //    watchers still get telemetry at their rate (it does not change, but views stay live).
    if (diverged || (paused_ && pending_steps_ == 0)) {
      wake_.wait_for(lock, std::chrono::milliseconds(200));
      lock.unlock();
      Publish(false);
      lock.lock();
      continue;
    }
    // 3. Single steps asked for while paused.
    if (pending_steps_ > 0) {
      --pending_steps_;
      const bool last = pending_steps_ == 0;
      lock.unlock();
      StepOnce();
      Publish(last);
      if (last) FinishSteps();
      lock.lock();
      continue;
    }
    // 4. Running: flat out, or paced to the wall clock times the speed factor.
    const std::optional<double> speed = speed_;
    lock.unlock();
    if (!speed) {
      for (int i = 0; i < kMaxSpeedBatch && !sim_->divergence(); ++i) {
        StepOnce();
        Publish(false);
      }
      lock.lock();
      continue;
    }
    const double elapsed = std::chrono::duration<double>(Clock::now() - anchor_wall_).count();
    const double target_s = anchor_sim_s_ + elapsed * *speed;
    const double dt = scenario_.physics.dt_s;
    if (sim_->time_s() + 0.5 * dt <= target_s) {
      StepOnce();
      Publish(false);
      if (target_s - sim_->time_s() > kMaxLag_s) Reanchor();
      lock.lock();
      continue;
    }
    const auto due =
        anchor_wall_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                           (sim_->time_s() + dt - anchor_sim_s_) / *speed));
    lock.lock();
    wake_.wait_until(lock, due, [this] { return stop_ || !mailbox_.empty(); });
  }
}

}  // namespace hexapod::server
