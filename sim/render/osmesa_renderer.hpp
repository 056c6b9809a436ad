#pragma once
// Offscreen pictures with Mesa's software OpenGL (OSMesa, llvmpipe): no GPU, no display.

#include <cstdint>
#include <memory>

#include "sim/render/renderer.hpp"

namespace hexapod::render {

/// Sets LP_NUM_THREADS=0 (llvmpipe rasterises on the calling thread instead of starting its own
/// threads on every core) unless the environment already sets it. Call once at process start,
/// before any other thread runs (setenv is not thread-safe) and before the first renderer.
void PreferSingleThreadedRasteriser();

/// Draws scenes with fixed-function OpenGL into its own offscreen buffer: a lit checker ground
/// with metre lines, terrain, the robot (segments in their controller's colour, feet lit on
/// contact, ground-force arrows, a shadow), the optional ghost of the target pose and the trail.
///
/// Threads: one OSMesa context per renderer, bound to the thread that calls Render(). A
/// renderer belongs to one thread (the render thread): create it, render with it and destroy it
/// there; never call it from two threads. Give each render thread its own renderer. The first
/// frame is slow (≈ 30 ms: llvmpipe compiles its shaders), later ones take ≈ 1–3 ms at 640×480.
class OsMesaRenderer final : public Renderer {
 public:
  /// Throws std::runtime_error when OSMesa cannot create a context.
  OsMesaRenderer();
  ~OsMesaRenderer() override;
  OsMesaRenderer(const OsMesaRenderer&) = delete;
  OsMesaRenderer& operator=(const OsMesaRenderer&) = delete;

  /// Bottom-up RGBA in the renderer's buffer (valid until the next call). Throws
  /// std::invalid_argument for a bad size or camera, std::runtime_error when OSMesa fails.
  ImageView Render(const Scene& scene, const Camera& camera, FrameSize size) override;

  /// How many frames so far cleared the depth buffer: over flat ground one in 255 (a frame draws
  /// the robot in front of every depth of the frames before, see docs/render.md).
  std::uint64_t depth_clears() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hexapod::render
