// The PNG writers call the media plugin (render/gl/media_plugin.hpp), which holds OpenCV's
// imgcodecs, so that a process that writes no image never loads it; media/image_codecs.cpp.
#include "viz/image_files.hpp"

#include "render/gl/media_plugin.hpp"

namespace viz {

void writeRgbPng(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  render::mediaPlugin().writePng(path, width, height, 3, 1, rgb);
}

void writeGray8Png(const std::string& path, int width, int height, const std::uint8_t* values) {
  render::mediaPlugin().writePng(path, width, height, 1, 1, values);
}

void writeGray16Png(const std::string& path, int width, int height, const std::uint16_t* values) {
  render::mediaPlugin().writePng(path, width, height, 1, 2, values);
}

}  // namespace viz
