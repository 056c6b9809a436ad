#pragma once
// Frames to files and messages: JPEG through TurboJPEG (streamed frames, numbered CLI frames) and
// PNG through libpng (stills).

#include <cstdint>
#include <span>
#include <vector>

#include "sim/render/renderer.hpp"

namespace hexapod::render {

inline constexpr int kDefaultJpegQuality = 80;

/// A TurboJPEG compressor with its output buffer preallocated for the largest frame seen
/// (tjBufSize, TJFLAG_NOREALLOC): encoding a frame of a size seen before allocates nothing.
/// 4:2:0 chroma subsampling. Owned and used by one thread (the render thread).
class JpegEncoder {
 public:
  /// Throws std::invalid_argument unless 1 <= quality <= 100, std::runtime_error when
  /// TurboJPEG cannot start.
  explicit JpegEncoder(int quality = kDefaultJpegQuality);
  ~JpegEncoder();
  JpegEncoder(const JpegEncoder&) = delete;
  JpegEncoder& operator=(const JpegEncoder&) = delete;

  /// Throws std::invalid_argument unless 1 <= quality <= 100.
  void set_quality(int quality);
  int quality() const { return quality_; }

  /// Compresses `image` (either row order). The bytes stay valid until the next Encode() or the
  /// encoder's destruction. Throws std::runtime_error with TurboJPEG's message on failure.
  std::span<const std::uint8_t> Encode(const ImageView& image);

 private:
  void* handle_ = nullptr;  // tjhandle
  unsigned char* buffer_ = nullptr;
  unsigned long capacity_ = 0;
  int quality_;
};

/// A PNG of `image` (8-bit RGB, alpha dropped; top row first whatever the view's order).
/// Throws std::runtime_error when libpng fails.
std::vector<std::uint8_t> EncodePng(const ImageView& image);

}  // namespace hexapod::render
