#pragma once
// The renderer interface: a Scene seen through a Camera becomes RGBA pixels. NullRenderer is its
// stand-in for code that needs a renderer but not a picture (it records what it was asked).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/render/camera.hpp"
#include "sim/render/scene.hpp"

namespace hexapod::render {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

/// Pixels a renderer drew: RGBA, 4 bytes per pixel, rows packed. OpenGL fills rows bottom-up,
/// so `bottom_up` is true for OsMesaRenderer (JpegEncoder and EncodePng handle either order).
/// A view into the renderer's own buffer: valid until its next Render() or its destruction.
struct ImageView {
  const std::uint8_t* rgba = nullptr;
  int width = 0;
  int height = 0;
  bool bottom_up = true;

  std::size_t bytes() const { return static_cast<std::size_t>(width) * height * 4; }
  /// The pixel in column x, row y counted from the top of the picture.
  Rgba At(int x, int y) const {
    const int row = bottom_up ? height - 1 - y : y;
    const std::uint8_t* p = rgba + (static_cast<std::size_t>(row) * width + x) * 4;
    return {p[0], p[1], p[2], p[3]};
  }
};

/// Draws scenes. An implementation may keep per-thread state (a GL context): each says which
/// thread may call it.
class Renderer {
 public:
  virtual ~Renderer() = default;
  /// Draws `scene` seen through `camera` into a frame of `size`. Throws std::invalid_argument
  /// for a size outside 16..1280 × 16..720 (ValidateFrameSize) or a bad camera.
  virtual ImageView Render(const Scene& scene, const Camera& camera, FrameSize size) = 0;
};

/// A renderer that draws nothing: it fills the frame with one colour and records each call.
/// For tests and for code paths that must run without OpenGL. Used by one thread at a time.
class NullRenderer final : public Renderer {
 public:
  struct Call {
    double t_s = 0.0;
    std::int64_t steps = 0;
    CameraMode camera = CameraMode::kFollow;
    FrameSize size;
  };

  explicit NullRenderer(Rgba fill = {0xff, 0x00, 0xff, 0xff}) : fill_(fill) {}
  ImageView Render(const Scene& scene, const Camera& camera, FrameSize size) override;
  const std::vector<Call>& calls() const { return calls_; }

 private:
  Rgba fill_;
  std::vector<std::uint8_t> pixels_;
  std::vector<Call> calls_;
};

}  // namespace hexapod::render
