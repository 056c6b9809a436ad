#pragma once
// Helpers of the render tests: colour comparison under lighting, a robot in a known pose.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "sim/render/palette.hpp"
#include "sim/render/renderer.hpp"

namespace hexapod::render::testing {

/// Whether `got` is `want` lit by some brightness k in [0.55, 1.1] (shading scales a colour;
/// up-facing surfaces have k = 1): every channel within `tolerance` of k·want, with k the
/// least-squares fit. A different hue fails however it is lit.
inline ::testing::AssertionResult LooksLike(Rgba got, Rgb want, double tolerance = 14.0) {
  const double g[3] = {static_cast<double>(got.r), static_cast<double>(got.g),
                       static_cast<double>(got.b)};
  const double w[3] = {static_cast<double>(want.r), static_cast<double>(want.g),
                       static_cast<double>(want.b)};
  const double k = (g[0] * w[0] + g[1] * w[1] + g[2] * w[2]) /
                   std::max(1.0, w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  double worst = 0.0;
  for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(g[c] - k * w[c]));
  char text[160];
  std::snprintf(text, sizeof text, "got #%02x%02x%02x, want %s scaled by k = %.2f (worst %.0f)",
                got.r, got.g, got.b, HexOf(want).c_str(), k, worst);
  if (k >= 0.55 && k <= 1.1 && worst <= tolerance) return ::testing::AssertionSuccess() << text;
  return ::testing::AssertionFailure() << text;
}

}  // namespace hexapod::render::testing
