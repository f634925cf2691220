#pragma once
// Texture images of the rendered surfaces: the seeded procedural pattern every surface gets
// by default (overlapping rectangles of random size and grey level, so the image is full of
// corners for a feature detector) and its mipmap chain. Pure CPU code with our own random
// stream: the same seed gives the same texels on every machine.

#include <cstdint>
#include <vector>

#include "slam/util/rng.hpp"

namespace render {

/// An RGB texture image. Texel (i, j) is rgb[3 (j width + i) + c]; row j = 0 lies at texture
/// coordinate t = 0 (see docs/rendering.md for how each surface is mapped).
struct SurfaceTexture {
  int width = 0;                   ///< texels along s; a power of two
  int height = 0;                  ///< texels along t; a power of two
  std::vector<std::uint8_t> rgb;   ///< width * height * 3 bytes
  /// Beyond [0, 1) the image repeats; when false the edge texels extend (GL_CLAMP_TO_EDGE),
  /// e.g. for a calibration board with a white margin.
  bool repeat = true;
};

struct PatternOptions {
  double rectangles_per_texel = 1.0 / 96.0;  ///< rectangles drawn per texel of the image; typical 1/200-1/50
  int min_size = 3;                          ///< smallest rectangle side [texels]; typical 2-6
  int max_size = 48;                         ///< largest rectangle side [texels]; typical 20-100
  double min_grey = 0.08;                    ///< darkest grey level of a rectangle [0, 1]
  double max_grey = 0.95;                    ///< brightest grey level [0, 1]
  double min_tint = 0.65;                    ///< lowest per-channel factor of the surface's tint [0, 1]; 1 = grey only
};

/// The corner-rich pattern: a mid-grey image overdrawn with rectangles whose sides are
/// log-uniform in [min_size, max_size] and whose grey levels are uniform, each at least 0.2
/// away from the grey it covers at its centre, all multiplied by one random tint per
/// surface. Rectangles wrap around the image edges, so a repeated texture has no seams.
/// width and height must be powers of two.
SurfaceTexture cornerPattern(int width, int height, slam::Rng& rng, const PatternOptions& options = {});

/// Mipmap level `level - 1` halved by 2 x 2 box averaging (rounding to nearest); a side of
/// one texel stays one. Our own filter, so that the chain does not depend on the driver.
SurfaceTexture halveTexture(const SurfaceTexture& t);

/// Smallest power of two >= n (n >= 1).
int nextPowerOfTwo(int n);

}  // namespace render
