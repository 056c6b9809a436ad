// JPEG (TurboJPEG) and PNG (libpng) encoding: sizes, row order, colours; the NullRenderer.

#include <gtest/gtest.h>
#include <png.h>
#include <turbojpeg.h>

#include <cstdlib>
#include <cstring>
#include <vector>

#include "sim/render/image_codec.hpp"
#include "tests/render/render_test_util.hpp"

namespace hexapod::render {
namespace {

// An RGBA picture whose top half is red and bottom half blue, in either row order.
struct TwoBands {
  std::vector<std::uint8_t> rgba;
  ImageView view;
  TwoBands(int width, int height, bool bottom_up) : rgba(std::size_t(width) * height * 4) {
    for (int row = 0; row < height; ++row) {
      const int y = bottom_up ? height - 1 - row : row;  // row counted from the top
      for (int x = 0; x < width; ++x) {
        std::uint8_t* p = &rgba[(std::size_t(row) * width + x) * 4];
        const bool top = y < height / 2;
        p[0] = top ? 220 : 20;
        p[1] = 30;
        p[2] = top ? 20 : 220;
        p[3] = 255;
      }
    }
    view = {rgba.data(), width, height, bottom_up};
  }
};

struct Decoded {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  Rgba At(int x, int y) const {
    const std::uint8_t* p = &rgb[(std::size_t(y) * width + x) * 3];
    return {p[0], p[1], p[2], 255};
  }
};

Decoded DecodeJpeg(std::span<const std::uint8_t> bytes) {
  tjhandle h = tjInitDecompress();
  Decoded d;
  int subsampling = 0, colourspace = 0;
  EXPECT_EQ(tjDecompressHeader3(h, bytes.data(), bytes.size(), &d.width, &d.height, &subsampling,
                                &colourspace),
            0)
      << tjGetErrorStr2(h);
  EXPECT_EQ(subsampling, TJSAMP_420);
  d.rgb.resize(std::size_t(d.width) * d.height * 3);
  EXPECT_EQ(
      tjDecompress2(h, bytes.data(), bytes.size(), d.rgb.data(), d.width, 0, d.height, TJPF_RGB, 0),
      0)
      << tjGetErrorStr2(h);
  tjDestroy(h);
  return d;
}

TEST(RenderJpeg, DecodesToTheRequestedSizeTopRowFirst) {
  JpegEncoder jpeg;
  EXPECT_EQ(jpeg.quality(), 80);
  for (const FrameSize size : {FrameSize{640, 480}, FrameSize{1280, 720}, FrameSize{333, 217}}) {
    for (const bool bottom_up : {true, false}) {
      const TwoBands picture(size.width, size.height, bottom_up);
      const auto bytes = jpeg.Encode(picture.view);
      ASSERT_GT(bytes.size(), 100u);
      EXPECT_EQ(bytes[0], 0xff);
      EXPECT_EQ(bytes[1], 0xd8);  // SOI
      const Decoded d = DecodeJpeg(bytes);
      EXPECT_EQ(d.width, size.width);
      EXPECT_EQ(d.height, size.height);
      EXPECT_TRUE(testing::LooksLike(d.At(size.width / 2, size.height / 4), {220, 30, 20}, 12))
          << "top band, bottom_up " << bottom_up;
      EXPECT_TRUE(testing::LooksLike(d.At(size.width / 2, 3 * size.height / 4), {20, 30, 220}, 12))
          << "bottom band, bottom_up " << bottom_up;
    }
  }
}

TEST(RenderJpeg, QualityChangesTheSizeAndIsChecked) {
  // Noise compresses badly: the quality shows in the size.
  std::vector<std::uint8_t> rgba(320 * 240 * 4);
  unsigned seed = 7;
  for (auto& v : rgba) v = static_cast<std::uint8_t>((seed = seed * 1103515245u + 12345u) >> 24);
  const ImageView noise{rgba.data(), 320, 240, true};
  JpegEncoder jpeg(95);
  const std::size_t high = jpeg.Encode(noise).size();
  jpeg.set_quality(30);
  const std::size_t low = jpeg.Encode(noise).size();
  EXPECT_LT(low, high / 2);
  EXPECT_THROW(JpegEncoder(0), std::invalid_argument);
  EXPECT_THROW(JpegEncoder(101), std::invalid_argument);
  EXPECT_THROW(jpeg.set_quality(-3), std::invalid_argument);
  EXPECT_EQ(jpeg.quality(), 30);
}

TEST(RenderPng, HasTheSignatureTheSizeAndTheExactPixelsTopRowFirst) {
  const TwoBands picture(97, 64, true);  // odd width: rows are not 4-byte multiples
  const std::vector<std::uint8_t> png = EncodePng(picture.view);
  const std::uint8_t signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  ASSERT_GT(png.size(), 33u);
  EXPECT_EQ(std::memcmp(png.data(), signature, 8), 0);
  EXPECT_EQ(std::memcmp(png.data() + 12, "IHDR", 4), 0);
  const auto be32 = [&](std::size_t at) {
    return (png[at] << 24) | (png[at + 1] << 16) | (png[at + 2] << 8) | png[at + 3];
  };
  EXPECT_EQ(be32(16), 97);
  EXPECT_EQ(be32(20), 64);

  // Lossless: libpng reads back exactly the view's pixels.
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  ASSERT_TRUE(png_image_begin_read_from_memory(&image, png.data(), png.size()));
  image.format = PNG_FORMAT_RGBA;
  std::vector<std::uint8_t> back(PNG_IMAGE_SIZE(image));
  ASSERT_TRUE(png_image_finish_read(&image, nullptr, back.data(), 0, nullptr));
  const ImageView decoded{back.data(), 97, 64, false};
  for (int y = 0; y < 64; y += 7) {
    for (int x = 0; x < 97; x += 11) EXPECT_EQ(decoded.At(x, y), picture.view.At(x, y));
  }
  EXPECT_EQ(decoded.At(0, 0).r, 220) << "red on top";
}

TEST(NullRenderer, FillsRecordsAndRefusesWhatTheRealOneRefuses) {
  NullRenderer renderer({10, 20, 30, 255});
  Scene scene;
  scene.t_s = 1.5;
  scene.steps = 300;
  const ImageView image = renderer.Render(scene, ParseCamera("top"), {64, 48});
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);
  EXPECT_EQ(image.At(0, 0), (Rgba{10, 20, 30, 255}));
  EXPECT_EQ(image.At(63, 47), (Rgba{10, 20, 30, 255}));
  EXPECT_THROW(renderer.Render(scene, Camera{}, {1281, 720}), std::invalid_argument);
  Camera bad;
  bad.fov_deg = 1.0;
  EXPECT_THROW(renderer.Render(scene, bad, {64, 48}), std::invalid_argument);
  ASSERT_EQ(renderer.calls().size(), 1u) << "refused calls are not recorded";
  EXPECT_EQ(renderer.calls()[0].t_s, 1.5);
  EXPECT_EQ(renderer.calls()[0].steps, 300);
  EXPECT_EQ(renderer.calls()[0].camera, CameraMode::kTop);
  EXPECT_EQ(renderer.calls()[0].size, (FrameSize{64, 48}));
  // Its frames encode like real ones.
  JpegEncoder jpeg;
  const Decoded d = DecodeJpeg(jpeg.Encode(renderer.Render(scene, Camera{}, {640, 480})));
  EXPECT_EQ(d.width, 640);
  EXPECT_TRUE(testing::LooksLike(d.At(320, 240), {10, 20, 30}, 4));
}

}  // namespace
}  // namespace hexapod::render
