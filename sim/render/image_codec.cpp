#include "sim/render/image_codec.hpp"

#include <png.h>
#include <turbojpeg.h>

#include <csetjmp>
#include <stdexcept>
#include <string>

namespace hexapod::render {
namespace {

void CheckQuality(int quality) {
  if (quality < 1 || quality > 100) {
    throw std::invalid_argument("JPEG quality must be in 1..100, got " + std::to_string(quality));
  }
}

}  // namespace

JpegEncoder::JpegEncoder(int quality) : quality_(quality) {
  CheckQuality(quality);
  handle_ = tjInitCompress();
  if (handle_ == nullptr) {
    throw std::runtime_error(std::string("TurboJPEG: ") + tjGetErrorStr2(nullptr));
  }
}

JpegEncoder::~JpegEncoder() {
  if (buffer_ != nullptr) tjFree(buffer_);
  if (handle_ != nullptr) tjDestroy(handle_);
}

void JpegEncoder::set_quality(int quality) {
  CheckQuality(quality);
  quality_ = quality;
}

std::span<const std::uint8_t> JpegEncoder::Encode(const ImageView& image) {
  // The worst case for this size and subsampling, allocated once per larger size.
  const unsigned long needed = tjBufSize(image.width, image.height, TJSAMP_420);
  if (needed > capacity_) {
    if (buffer_ != nullptr) tjFree(buffer_);
    buffer_ = tjAlloc(static_cast<int>(needed));
    if (buffer_ == nullptr) throw std::runtime_error("TurboJPEG: cannot allocate the buffer");
    capacity_ = needed;
  }
  unsigned long size = capacity_;
  const int flags = TJFLAG_NOREALLOC | (image.bottom_up ? TJFLAG_BOTTOMUP : 0);
  if (tjCompress2(handle_, image.rgba, image.width, image.width * 4, image.height, TJPF_RGBA,
                  &buffer_, &size, TJSAMP_420, quality_, flags) != 0) {
    throw std::runtime_error(std::string("TurboJPEG: ") + tjGetErrorStr2(handle_));
  }
  return {buffer_, size};
}

namespace {

struct PngSink {
  std::vector<std::uint8_t>* out;
};

void PngWrite(png_structp png, png_bytep data, png_size_t length) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  sink->out->insert(sink->out->end(), data, data + length);
}

void PngFlush(png_structp) {}

// libpng reports errors by longjmp; everything that needs destroying lives outside the jump.
bool WritePng(const ImageView& image, std::vector<std::uint8_t>& out,
              std::vector<png_bytep>& rows) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (png == nullptr) return false;
  png_infop info = png_create_info_struct(png);
  if (info == nullptr) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  PngSink sink{&out};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &sink, PngWrite, PngFlush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  // Stills are few: a middle compression level, a good size for little time.
  png_set_compression_level(png, 6);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

std::vector<std::uint8_t> EncodePng(const ImageView& image) {
  // RGB rows, top first: the flip of a bottom-up view is the order of the row pointers.
  const std::size_t stride = static_cast<std::size_t>(image.width) * 3;
  std::vector<std::uint8_t> rgb(stride * image.height);
  for (int y = 0; y < image.height; ++y) {
    const int src_row = image.bottom_up ? image.height - 1 - y : y;
    const std::uint8_t* src = image.rgba + static_cast<std::size_t>(src_row) * image.width * 4;
    std::uint8_t* dst = rgb.data() + y * stride;
    for (int x = 0; x < image.width; ++x) {
      dst[3 * x] = src[4 * x];
      dst[3 * x + 1] = src[4 * x + 1];
      dst[3 * x + 2] = src[4 * x + 2];
    }
  }
  std::vector<png_bytep> rows(image.height);
  for (int y = 0; y < image.height; ++y) rows[y] = rgb.data() + y * stride;
  std::vector<std::uint8_t> out;
  if (!WritePng(image, out, rows)) throw std::runtime_error("libpng failed to write a PNG");
  return out;
}

}  // namespace hexapod::render
