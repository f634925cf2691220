#pragma once
// An 8-bit image with interleaved channels (grey: 1, colour: 3 in the caller's order, e.g. BGR
// as OpenCV decodes), and a binary label image, the types the detection chain passes around.
// std only, so slam/detection runs without OpenCV; the CLI and the tests convert from cv::Mat.

#include <cstdint>
#include <vector>

namespace slam::detection {

struct ImageU8 {
  int width = 0;
  int height = 0;
  int channels = 1;             ///< 1 (grey) or 3 (colour)
  std::vector<std::uint8_t> data;  ///< row-major, channels interleaved: width * height * channels bytes

  ImageU8() = default;
  ImageU8(int w, int h, int c) : width(w), height(h), channels(c), data(static_cast<std::size_t>(w) * h * c, 0) {}
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
};

/// A binary labelling: 0 background, 1 foreground, one byte per pixel, row-major.
struct LabelImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> labels;

  LabelImage() = default;
  LabelImage(int w, int h) : width(w), height(h), labels(static_cast<std::size_t>(w) * h, 0) {}
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
};

}  // namespace slam::detection
