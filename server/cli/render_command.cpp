// `hexapod render`: numbered JPEG frames of a walk and one PNG still, drawn offscreen (OSMesa).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "server/cli/command.hpp"
#include "server/cli/output_file.hpp"
#include "server/cli/progress.hpp"
#include "server/cli/walk_options.hpp"
#include "sim/render/image_codec.hpp"
#include "sim/render/osmesa_renderer.hpp"

namespace hexapod::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct RenderOptions {
  double seconds = 10.0;
  double fps = 30.0;
  std::string size = "640x480";
  std::string camera = "follow";
  int quality = render::kDefaultJpegQuality;
  bool ghost = false;
  bool no_trail = false;
  WalkOptions walk;
  std::string out;
};

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

void WriteBytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  PendingFile file(path);
  file.stream().write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  file.Commit();
}

int RunRender(const RenderOptions& o) {
  // Validate everything before writing anything.
  render::FrameSize size;
  render::Camera camera;
  Scenario scenario;
  std::unique_ptr<Simulation> sim;
  try {
    size = render::ParseFrameSize(o.size);
    camera = render::ParseCamera(o.camera);
    scenario = BuildScenario(o.walk);
    sim = BuildWalk(o.walk, scenario);
    if (fs::exists(o.out) && !fs::is_directory(o.out)) {
      throw std::invalid_argument("--out '" + o.out + "' exists and is not a directory");
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "hexapod render: %s\n", e.what());
    return kExitBadInput;
  }

  render::PreferSingleThreadedRasteriser();  // still single-threaded here
  render::OsMesaRenderer renderer;
  render::JpegEncoder jpeg(o.quality);
  fs::create_directories(o.out);

  // Frame k shows the first step at or after k / fps (cf. MuJoCo's record.cc), from t = 0.
  render::SceneSource source(*sim);
  const render::SceneOptions scene_options{o.ghost, !o.no_trail};
  const int frames = std::max(1, static_cast<int>(std::llround(o.seconds * o.fps)));
  int next = 0;
  double render_ms = 0.0, encode_ms = 0.0, first_ms = 0.0;
  std::size_t jpeg_bytes = 0;
  const auto draw_due_frames = [&](const Simulation& s) {
    while (next < frames && s.time_s() + 1e-9 >= next / o.fps) {
      const render::Scene scene = source.Extract(s, scene_options);
      const auto t0 = Clock::now();
      const render::ImageView image = renderer.Render(scene, camera, size);
      const auto t1 = Clock::now();
      const auto bytes = jpeg.Encode(image);
      const auto t2 = Clock::now();
      // The first frame includes llvmpipe's shader compilation: reported on its own.
      (next == 0 ? first_ms : render_ms) += Ms(t1 - t0);
      if (next > 0) encode_ms += Ms(t2 - t1);
      jpeg_bytes += bytes.size();
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.jpg", next);
      WriteBytes((fs::path(o.out) / name).string(), bytes.data(), bytes.size());
      ++next;
    }
  };

  ProgressBar progress("render", o.seconds, "s");
  draw_due_frames(*sim);
  RunWalk(*sim, o.seconds, [&](const Simulation& s) {
    source.Observe(s);
    draw_due_frames(s);
    progress.Update(s.time_s());
  });
  progress.Finish();

  if (const auto& d = sim->divergence()) {
    std::fprintf(stderr, "hexapod render: diverged at t = %.3f s: %s; %d frames kept in %s\n",
                 d->t_s, d->reason.c_str(), next, o.out.c_str());
    return kExitDiverged;
  }
  // The still: the end of the walk, with the whole trail.
  const render::ImageView still =
      renderer.Render(source.Extract(*sim, scene_options), camera, size);
  const std::vector<std::uint8_t> png = render::EncodePng(still);
  WriteBytes((fs::path(o.out) / "still.png").string(), png.data(), png.size());

  const int timed = std::max(1, next - 1);
  std::printf(
      "%d frames (%s, %g fps, JPEG q%d, %.1f KB mean) and still.png in %s\n"
      "per frame: render %.2f ms, encode %.2f ms (first frame %.1f ms)\n",
      next, render::FormatFrameSize(size).c_str(), o.fps, o.quality,
      static_cast<double>(jpeg_bytes) / 1024.0 / std::max(1, next), o.out.c_str(),
      render_ms / timed, encode_ms / timed, first_ms);
  return kExitOk;
}

}  // namespace

Command AddRenderCommand(CLI::App& root) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* app = root.add_subcommand(
      "render", "Render a walk offscreen: numbered JPEG frames and a PNG still (docs/render.md)");
  app->add_option("--seconds", o->seconds, "Simulated duration")
      ->capture_default_str()
      ->check(CLI::Range(0.005, 3600.0));
  app->add_option("--fps", o->fps, "Frames per simulated second")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 60.0));
  app->add_option("--size", o->size, "Frame size WIDTHxHEIGHT, at most 1280x720")
      ->capture_default_str();
  app->add_option("--camera", o->camera,
                  "follow, orbit:az=-60,el=26,dist=2.8, fixed:x=3.5,y=-2,z=1.8,tx=0,ty=1,tz=0.15 "
                  "or top:dist=3.5 (docs/render.md)")
      ->capture_default_str();
  app->add_option("--quality", o->quality, "JPEG quality")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  app->add_flag("--ghost", o->ghost, "Draw the target pose as a translucent ghost");
  app->add_flag("--no-trail", o->no_trail, "Do not draw the walked trail");
  AddWalkOptions(*app, o->walk);
  app->add_option("--out", o->out, "Directory for frame_00000.jpg ... and still.png")->required();
  return {app, [o] { return RunRender(*o); }};
}

}  // namespace hexapod::cli
