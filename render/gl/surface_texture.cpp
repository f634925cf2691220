#include "render/gl/surface_texture.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace render {

namespace {

std::uint8_t toByte(double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

}  // namespace

int nextPowerOfTwo(int n) {
  int p = 1;
  while (p < n) p <<= 1;
  return p;
}

SurfaceTexture cornerPattern(int width, int height, slam::Rng& rng, const PatternOptions& o) {
  assert(width > 0 && height > 0 && (width & (width - 1)) == 0 && (height & (height - 1)) == 0);
  assert(o.min_size >= 1 && o.max_size >= o.min_size);
  // Work in grey first, tint at the end: the tint is one factor per channel for the surface.
  std::vector<double> grey(static_cast<std::size_t>(width) * height, 0.5);
  const double area = static_cast<double>(width) * height;
  const long count = std::max(1L, std::lround(area * o.rectangles_per_texel));
  const double log_min = std::log(static_cast<double>(o.min_size));
  const double log_max = std::log(static_cast<double>(o.max_size) + 1.0);
  // Rectangles no larger than the image, so that wrapping never covers a texel twice.
  const int cap_w = std::min(o.max_size, width), cap_h = std::min(o.max_size, height);
  for (long k = 0; k < count; ++k) {
    const int w = std::min(cap_w, static_cast<int>(std::exp(rng.uniform(log_min, log_max))));
    const int h = std::min(cap_h, static_cast<int>(std::exp(rng.uniform(log_min, log_max))));
    const int x0 = static_cast<int>(rng.uniformInt(static_cast<std::uint64_t>(width)));
    const int y0 = static_cast<int>(rng.uniformInt(static_cast<std::uint64_t>(height)));
    // A level that differs from what it covers, so that its edges and corners have contrast.
    const double under = grey[static_cast<std::size_t>((y0 + h / 2) % height) * width + (x0 + w / 2) % width];
    double g = rng.uniform(o.min_grey, o.max_grey);
    for (int tries = 0; tries < 8 && std::abs(g - under) < 0.2; ++tries) g = rng.uniform(o.min_grey, o.max_grey);
    for (int j = 0; j < h; ++j) {
      double* row = &grey[static_cast<std::size_t>((y0 + j) % height) * width];
      for (int i = 0; i < w; ++i) row[(x0 + i) % width] = g;
    }
  }
  double tint[3];
  for (double& c : tint) c = rng.uniform(o.min_tint, 1.0);

  SurfaceTexture t;
  t.width = width;
  t.height = height;
  t.rgb.resize(grey.size() * 3);
  for (std::size_t n = 0; n < grey.size(); ++n)
    for (int c = 0; c < 3; ++c) t.rgb[3 * n + c] = toByte(grey[n] * tint[c]);
  return t;
}

SurfaceTexture halveTexture(const SurfaceTexture& t) {
  SurfaceTexture h;
  h.width = std::max(1, t.width / 2);
  h.height = std::max(1, t.height / 2);
  h.repeat = t.repeat;
  h.rgb.resize(static_cast<std::size_t>(h.width) * h.height * 3);
  const int sx = t.width > 1 ? 2 : 1, sy = t.height > 1 ? 2 : 1;
  for (int j = 0; j < h.height; ++j)
    for (int i = 0; i < h.width; ++i)
      for (int c = 0; c < 3; ++c) {
        int sum = 0;
        for (int dj = 0; dj < sy; ++dj)
          for (int di = 0; di < sx; ++di)
            sum += t.rgb[3 * (static_cast<std::size_t>(sy * j + dj) * t.width + (sx * i + di)) + c];
        const int n = sx * sy;
        h.rgb[3 * (static_cast<std::size_t>(j) * h.width + i) + c] = static_cast<std::uint8_t>((sum + n / 2) / n);
      }
  return h;
}

}  // namespace render
