#pragma once
// Inside the media plugin: video files through OpenCV's videoio (media/video_io.cpp).
#include <memory>
#include <string>

#include "render/gl/media_plugin.hpp"

namespace render {

std::unique_ptr<VideoSink> openMjpegWriter(const std::string& path, int width, int height, double fps, int jpeg_quality);
std::unique_ptr<VideoSource> openFfmpegReader(const std::string& path);

}  // namespace render
