#include "viz/video_writer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "render/gl/media_plugin.hpp"

namespace viz {
namespace fs = std::filesystem;

namespace {

bool endsWithAvi(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".avi";
}

void removeQuietly(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
}

}  // namespace

// The encoder is OpenCV's, in the media plugin (media/video_io.cpp), loaded on the first video.
struct VideoWriter::Impl {
  std::unique_ptr<render::VideoSink> sink;
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps, int jpeg_quality)
    : path_(path), tmp_path_(path + ".tmp.avi"), width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument(path + ": video frame size " + std::to_string(width) + " x " + std::to_string(height) +
                                ", expected positive");
  if (!(fps > 0.0) || !std::isfinite(fps))
    throw std::invalid_argument(path + ": video frame rate " + std::to_string(fps) + ", expected > 0");
  if (jpeg_quality < 1 || jpeg_quality > 100)
    throw std::invalid_argument(path + ": JPEG quality " + std::to_string(jpeg_quality) + ", expected 1..100");
  if (!endsWithAvi(path))
    throw std::runtime_error(path + ": cannot write a video there: expected a file name ending in .avi (Motion-JPEG AVI)");

  impl_ = std::make_unique<Impl>();
  // The temporary name ends in .avi too: the MJPEG writer refuses any other name.
  impl_->sink = render::mediaPlugin().openVideoWriter(tmp_path_, width, height, fps, jpeg_quality);
  if (!impl_->sink) {
    impl_.reset();
    removeQuietly(tmp_path_);
    throw std::runtime_error(path + ": cannot open for writing (Motion-JPEG AVI through OpenCV, temporary file " +
                             tmp_path_ + ")");
  }
}

VideoWriter::~VideoWriter() {
  if (!impl_) return;
  impl_->sink->release();
  impl_.reset();
  removeQuietly(tmp_path_);
}

VideoWriter::VideoWriter(VideoWriter&&) noexcept = default;

VideoWriter& VideoWriter::operator=(VideoWriter&& other) noexcept {
  if (this != &other) {
    if (impl_) {  // abandon what this one was writing, as the destructor would
      impl_->sink->release();
      impl_.reset();
      removeQuietly(tmp_path_);
    }
    impl_ = std::move(other.impl_);
    path_ = std::move(other.path_);
    tmp_path_ = std::move(other.tmp_path_);
    width_ = other.width_;
    height_ = other.height_;
    frames_ = other.frames_;
  }
  return *this;
}

void VideoWriter::write(const std::vector<std::uint8_t>& rgb) {
  if (!impl_) throw std::logic_error(path_ + ": video frame written after close()");
  const std::size_t expected = static_cast<std::size_t>(width_) * height_ * 3;
  if (rgb.size() != expected)
    throw std::invalid_argument(path_ + ": video frame of " + std::to_string(rgb.size()) + " bytes, expected " +
                                std::to_string(width_) + " x " + std::to_string(height_) + " x 3 = " +
                                std::to_string(expected));
  impl_->sink->write(rgb.data());
  ++frames_;
}

void VideoWriter::close() {
  if (!impl_) return;
  // release() writes the AVI index and closes the file; OpenCV reports no write errors, so
  // the least check is that a file is there.
  impl_->sink->release();
  impl_.reset();
  std::error_code ec;
  if (!fs::is_regular_file(tmp_path_, ec) || fs::file_size(tmp_path_, ec) == 0 || ec) {
    removeQuietly(tmp_path_);
    throw std::runtime_error(path_ + ": writing the video failed (temporary file " + tmp_path_ + " missing or empty)");
  }
  fs::rename(tmp_path_, path_, ec);
  if (ec) {
    removeQuietly(tmp_path_);
    throw std::runtime_error(path_ + ": cannot rename the written video " + tmp_path_ + " onto it: " + ec.message());
  }
}

}  // namespace viz
