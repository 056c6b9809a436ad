#include "server/render_worker.hpp"

#include <spdlog/spdlog.h>

#include <cstring>

#include "sim/render/image_codec.hpp"
#include "sim/render/osmesa_renderer.hpp"

namespace hexapod::server {

using nlohmann::json;

namespace {

void PutLe(std::string& out, std::size_t at, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out[at + i] = static_cast<char>((value >> (8 * i)) & 0xff);
}

}  // namespace

FrameSettings FrameSettingsFromJson(const json& j) {
  FrameSettings s;
  if (j.contains("fps")) s.fps = j["fps"].get<double>();
  if (j.contains("width")) s.size.width = j["width"].get<int>();
  if (j.contains("height")) s.size.height = j["height"].get<int>();
  if (j.contains("quality")) s.quality = j["quality"].get<int>();
  if (!(s.fps >= 1.0 && s.fps <= 60.0)) throw std::invalid_argument("fps: 1 to 60");
  if (s.quality < 10 || s.quality > 95) throw std::invalid_argument("quality: 10 to 95");
  render::ValidateFrameSize(s.size);
  if (j.contains("camera")) {
    const json& c = j["camera"];
    const std::string mode = c.value("mode", "follow");
    if (mode == "follow") {
      s.camera.mode = render::CameraMode::kFollow;
    } else if (mode == "orbit") {
      s.camera.mode = render::CameraMode::kOrbit;
    } else if (mode == "fixed") {
      s.camera.mode = render::CameraMode::kFixed;
    } else if (mode == "top") {
      s.camera.mode = render::CameraMode::kTop;
      s.camera.distance_m = 3.5;
    } else {
      throw std::invalid_argument("camera.mode: follow, orbit, fixed or top, got '" + mode + "'");
    }
    if (c.contains("azimuth_deg")) s.camera.azimuth_deg = c["azimuth_deg"].get<double>();
    if (c.contains("elevation_deg")) s.camera.elevation_deg = c["elevation_deg"].get<double>();
    if (c.contains("distance_m")) s.camera.distance_m = c["distance_m"].get<double>();
    s.camera.Validate();
  }
  return s;
}

std::string FrameMessage(std::uint64_t frame_number, double t_s, render::FrameSize size,
                         const std::uint8_t* jpeg, std::size_t bytes) {
  std::string out(kFrameHeaderBytes + bytes, '\0');
  std::memcpy(out.data(), "HXF1", 4);
  PutLe(out, 4, kFrameHeaderBytes, 4);
  PutLe(out, 8, frame_number, 8);
  std::uint64_t t_bits;
  static_assert(sizeof t_bits == sizeof t_s);
  std::memcpy(&t_bits, &t_s, sizeof t_bits);
  PutLe(out, 16, t_bits, 8);
  PutLe(out, 24, static_cast<std::uint64_t>(size.width), 2);
  PutLe(out, 26, static_cast<std::uint64_t>(size.height), 2);
  out[28] = 1;  // JPEG
  std::memcpy(out.data() + kFrameHeaderBytes, jpeg, bytes);
  return out;
}

RenderWorker::RenderWorker() {
  thread_ = std::thread([this] { Run(); });
  std::unique_lock lock(mutex_);
  wake_.wait(lock, [this] { return ready_; });
}

RenderWorker::~RenderWorker() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

bool RenderWorker::available() const {
  std::lock_guard lock(mutex_);
  return error_.empty();
}

std::string RenderWorker::error() const {
  std::lock_guard lock(mutex_);
  return error_;
}

std::int64_t RenderWorker::frames() const {
  std::lock_guard lock(mutex_);
  return frames_;
}

void RenderWorker::Watch(const std::shared_ptr<SessionRunner>& runner,
                         const std::shared_ptr<MessageSink>& sink, const FrameSettings& settings) {
  {
    std::lock_guard lock(mutex_);
    for (auto& w : watchers_) {
      if (w.key == sink.get()) {
        w.settings = settings;
        w.last_scene = 0;  // the new settings deserve a frame even when paused
        w.next_due = Clock::now();
        wake_.notify_all();
        return;
      }
    }
    watchers_.push_back({runner, sink, sink.get(), settings, Clock::now(), 0, 0});
  }
  runner->AddSceneWatcher(+1);
  wake_.notify_all();
}

void RenderWorker::Unwatch(const MessageSink* sink) {
  std::shared_ptr<SessionRunner> runner;
  {
    std::lock_guard lock(mutex_);
    const auto it = std::find_if(watchers_.begin(), watchers_.end(),
                                 [&](const Watcher& w) { return w.key == sink; });
    if (it == watchers_.end()) return;
    runner = it->runner.lock();
    watchers_.erase(it);
  }
  if (runner) runner->AddSceneWatcher(-1);
}

std::vector<std::uint8_t> RenderWorker::RenderOnce(const std::shared_ptr<SessionRunner>& runner,
                                                   const FrameSettings& settings) {
  if (!available()) throw std::runtime_error("frames are not available: " + error());
  auto scene = runner->CaptureScene();
  if (scene.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    throw std::runtime_error("the session did not hand over a scene in time");
  }
  auto job = std::make_shared<OneShot>();
  job->scene = scene.get();
  job->settings = settings;
  auto result = job->result.get_future();
  {
    std::lock_guard lock(mutex_);
    one_shots_.push_back(job);
  }
  wake_.notify_all();
  if (result.wait_for(std::chrono::seconds(10)) != std::future_status::ready) {
    throw std::runtime_error("the render thread did not answer in time");
  }
  return result.get();
}

void RenderWorker::Run() {
  std::unique_ptr<render::OsMesaRenderer> renderer;
  std::unique_ptr<render::JpegEncoder> encoder;
  try {
    renderer = std::make_unique<render::OsMesaRenderer>();
    encoder = std::make_unique<render::JpegEncoder>();
  } catch (const std::exception& e) {
    std::lock_guard lock(mutex_);
    error_ = e.what();
    spdlog::warn("event=frames_unavailable error=\"{}\"", error_);
  }
  {
    std::lock_guard lock(mutex_);
    ready_ = true;
  }
  wake_.notify_all();
  if (!renderer) {
    std::unique_lock lock(mutex_);
    wake_.wait(lock, [this] { return stop_; });
    return;
  }

  const auto encode = [&](const render::Scene& scene, const FrameSettings& s) {
    encoder->set_quality(s.quality);
    return encoder->Encode(renderer->Render(scene, s.camera, s.size));
  };

  std::unique_lock lock(mutex_);
  while (!stop_) {
    // One-shot frames first: someone is waiting on an HTTP request.
    if (!one_shots_.empty()) {
      auto job = one_shots_.front();
      one_shots_.pop_front();
      lock.unlock();
      try {
        const auto jpeg = encode(job->scene, job->settings);
        job->result.set_value(std::vector<std::uint8_t>(jpeg.begin(), jpeg.end()));
      } catch (...) {
        job->result.set_exception(std::current_exception());
      }
      lock.lock();
      ++frames_;
      continue;
    }
    // The watcher most overdue, if any is due; else sleep until the next one is.
    const auto now = Clock::now();
    Watcher* due = nullptr;
    auto next = now + std::chrono::seconds(1);
    for (auto& w : watchers_) {
      if (w.next_due <= now && (!due || w.next_due < due->next_due)) due = &w;
      next = std::min(next, w.next_due);
    }
    if (!due) {
      wake_.wait_until(lock, next);
      continue;
    }
    auto runner = due->runner.lock();
    auto sink = due->sink.lock();
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(1.0 / due->settings.fps));
    due->next_due = std::max(due->next_due + period, now);
    if (!runner || !sink) continue;  // going away: Unwatch() will remove it
    render::Scene scene;
    std::uint64_t version = 0;
    if (!runner->LatestScene(scene, version) || version == due->last_scene) continue;
    due->last_scene = version;
    const FrameSettings settings = due->settings;
    const std::uint64_t number = due->frame_number++;
    lock.unlock();
    try {
      const auto jpeg = encode(scene, settings);
      sink->SendFrame(std::make_shared<const std::string>(
          FrameMessage(number, scene.t_s, settings.size, jpeg.data(), jpeg.size())));
    } catch (const std::exception& e) {
      spdlog::warn("event=frame_failed error=\"{}\"", e.what());
    }
    lock.lock();
    ++frames_;
  }
}

}  // namespace hexapod::server
