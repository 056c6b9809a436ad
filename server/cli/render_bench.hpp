#pragma once
// The `render` entry of `hexapod bench`: what a frame costs (scene, render, encode).

#include <nlohmann/json.hpp>

namespace hexapod::cli {

/// Renders and encodes `frames` frames of a default walk (30 frames per simulated second,
/// 640×480, follow camera, JPEG q80) after one more, the first, whose time (llvmpipe compiling
/// its shaders) is reported on its own. Wall-clock figures per frame: {"size", "quality",
/// "camera", "frames", "first_frame_ms", "render_ms", "encode_ms", "render_encode_ms",
/// "render_encode_cpu_ms" (this thread's CPU time: less sensitive to a busy machine),
/// "extract_us" (each {"mean", "p95"}), "jpeg_bytes" ({"mean", "max"}), "png_ms", "png_bytes",
/// "lp_num_threads"}. Call it before any other thread runs (it sets LP_NUM_THREADS).
nlohmann::json RunRenderBench(int frames);

}  // namespace hexapod::cli
