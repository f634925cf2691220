#pragma once
// Inside the media plugin: PNG files through OpenCV's imgcodecs (media/image_codecs.cpp).
#include <string>

namespace render {

void writePngFile(const std::string& path, int width, int height, int channels, int bytes_per_sample, const void* data);

}  // namespace render
