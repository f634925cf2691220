#include "viz/video_reader.hpp"

#include <stdexcept>

#include "render/gl/media_plugin.hpp"

namespace viz {

VideoReader::VideoReader(const std::string& path) : source_(render::mediaPlugin().openVideoReader(path)) {
  // FFmpeg only: the other back ends (GStreamer, image sequences) add nothing for files and
  // print their own failures for a file FFmpeg refuses.
  if (!source_)
    throw std::invalid_argument(path + ": cannot open it as a video (OpenCV with FFmpeg found no decodable stream)");
}

VideoReader::~VideoReader() = default;

bool VideoReader::read(std::vector<std::uint8_t>* bgr, int* width, int* height) { return source_->read(bgr, width, height); }
int VideoReader::declaredFrames() const { return source_->declaredFrames(); }
double VideoReader::fps() const { return source_->fps(); }

}  // namespace viz
