#include "server/cli/render_bench.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <numeric>
#include <string>
#include <vector>

#include "server/cli/progress.hpp"
#include "sim/render/image_codec.hpp"
#include "sim/render/osmesa_renderer.hpp"

namespace hexapod::cli {
namespace {

using Clock = std::chrono::steady_clock;

// This thread's CPU time (s): on a shared machine, what the frame cost apart from waiting.
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double Since(Clock::time_point t0, double unit_per_s) {
  return std::chrono::duration<double>(Clock::now() - t0).count() * unit_per_s;
}

nlohmann::json MeanP95(std::vector<double> v) {
  if (v.empty()) return {{"mean", nullptr}, {"p95", nullptr}};
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  // Nearest rank.
  const auto rank = static_cast<std::size_t>(std::ceil(0.95 * static_cast<double>(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(rank), v.end());
  return {{"mean", mean}, {"p95", v[rank]}};
}

}  // namespace

nlohmann::json RunRenderBench(int frames) {
  render::PreferSingleThreadedRasteriser();
  constexpr double kFps = 30.0;
  const render::FrameSize size{640, 480};
  const render::Camera camera;
  Simulation sim{Scenario{}};
  render::SceneSource source(sim);
  render::OsMesaRenderer renderer;
  render::JpegEncoder jpeg(render::kDefaultJpegQuality);

  std::vector<double> render_ms, encode_ms, total_ms, cpu_ms, extract_us, bytes;
  double first_ms = 0.0;
  render::ImageView last;
  ProgressBar bar("bench render", frames, "frames");
  for (int k = 0; k <= frames; ++k) {
    // The walk up to this frame's time, the trail followed step by step.
    while (sim.time_s() + 1e-9 < k / kFps && sim.Step()) source.Observe(sim);
    if (sim.divergence()) break;
    const auto t0 = Clock::now();
    const render::Scene scene = source.Extract(sim);
    const double extract = Since(t0, 1e6);
    const double cpu0 = ThreadCpuSeconds();
    const auto t1 = Clock::now();
    last = renderer.Render(scene, camera, size);
    const double draw = Since(t1, 1e3);
    const auto t2 = Clock::now();
    const auto jpeg_bytes = jpeg.Encode(last);
    const double encode = Since(t2, 1e3);
    const double cpu = 1e3 * (ThreadCpuSeconds() - cpu0);
    if (k == 0) {  // llvmpipe compiles its shaders during the first frame
      first_ms = draw;
      continue;
    }
    extract_us.push_back(extract);
    render_ms.push_back(draw);
    encode_ms.push_back(encode);
    total_ms.push_back(draw + encode);
    cpu_ms.push_back(cpu);
    bytes.push_back(static_cast<double>(jpeg_bytes.size()));
    bar.Update(k);
  }
  bar.Finish();
  const auto t3 = Clock::now();
  const std::vector<std::uint8_t> png = render::EncodePng(last);
  const double png_ms = Since(t3, 1e3);

  const char* threads = std::getenv("LP_NUM_THREADS");
  return {{"size", render::FormatFrameSize(size)},
          {"quality", jpeg.quality()},
          {"camera", render::FormatCamera(camera)},
          {"frames", render_ms.size()},
          {"first_frame_ms", first_ms},
          {"render_ms", MeanP95(render_ms)},
          {"encode_ms", MeanP95(encode_ms)},
          {"render_encode_ms", MeanP95(total_ms)},
          {"render_encode_cpu_ms", MeanP95(cpu_ms)},
          {"extract_us", MeanP95(extract_us)},
          {"jpeg_bytes",
           {{"mean", MeanP95(bytes)["mean"]},
            {"max", bytes.empty() ? 0.0 : *std::max_element(bytes.begin(), bytes.end())}}},
          {"png_ms", png_ms},
          {"png_bytes", png.size()},
          {"lp_num_threads", threads ? threads : ""}};
}

}  // namespace hexapod::cli
