#pragma once
// viz::VideoWriter: RGB frames into a Motion-JPEG .avi file through OpenCV's own encoder
// (cv::CAP_OPENCV_MJPEG, no ffmpeg). The file is written under a temporary name and renamed
// onto its path by close(), so an interrupted run leaves no half-written video.
// docs/rendering.md, "Overlays and video".

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace viz {

class VideoWriter {
 public:
  /// Opens `<path>.tmp.avi` for writing. `path` must end in ".avi" (any case): OpenCV's MJPEG
  /// writer opens no other names. Throws std::runtime_error naming the path when the file
  /// cannot be opened, std::invalid_argument for a bad size, fps or quality.
  /// @param width, height  frame size [px], > 0
  /// @param fps            frame rate written in the header [frames/s], > 0; typical 30
  /// @param jpeg_quality   JPEG quality of every frame, 1..100; typical 90
  VideoWriter(const std::string& path, int width, int height, double fps, int jpeg_quality = 90);
  /// Without close(): the temporary file is removed and nothing appears at path.
  ~VideoWriter();
  VideoWriter(VideoWriter&&) noexcept;
  VideoWriter& operator=(VideoWriter&&) noexcept;
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Appends a frame: width * height * 3 bytes, R G B, row 0 the top. Throws
  /// std::invalid_argument for another size, std::logic_error after close().
  void write(const std::vector<std::uint8_t>& rgb);

  /// Finishes the file and renames it onto path (replacing a file there). Throws
  /// std::runtime_error naming the path if that fails (the temporary file is then removed).
  /// A second call does nothing.
  void close();

  const std::string& path() const { return path_; }
  const std::string& temporaryPath() const { return tmp_path_; }
  int framesWritten() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;  // null once closed (or moved from)
  std::string path_;
  std::string tmp_path_;
  int width_ = 0;
  int height_ = 0;
  int frames_ = 0;
};

}  // namespace viz
