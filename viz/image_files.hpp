#pragma once
// PNG files of rendered images, encoded by OpenCV's imgcodecs (inside the .cpp): 8-bit RGB
// colour, and 16-bit single-channel images for depth in millimetres and surface ids
// (docs/rendering.md). The bytes are those of cv::imwrite with its default PNG settings.

#include <cstdint>
#include <string>

namespace viz {

/// Writes `width` x `height` pixels of 3 bytes R G B (row 0 the top, rows packed) as an 8-bit
/// colour PNG. Throws std::runtime_error naming the path when it cannot be written.
void writeRgbPng(const std::string& path, int width, int height, const std::uint8_t* rgb);

/// Writes `width` x `height` bytes (row 0 the top, rows packed) as an 8-bit grey PNG.
/// Throws std::runtime_error naming the path when it cannot be written.
void writeGray8Png(const std::string& path, int width, int height, const std::uint8_t* values);

/// Writes `width` x `height` 16-bit values (row 0 the top, rows packed) as a 16-bit grey PNG.
/// Throws std::runtime_error naming the path when it cannot be written.
void writeGray16Png(const std::string& path, int width, int height, const std::uint16_t* values);

}  // namespace viz
