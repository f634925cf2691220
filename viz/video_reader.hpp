#pragma once
// viz::VideoReader: the frames of a video file, decoded by OpenCV with FFmpeg in the media
// plugin (render/gl/media_plugin.hpp), as B G R bytes.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace render {
class VideoSource;
}

namespace viz {

class VideoReader {
 public:
  /// Opens path. Throws std::invalid_argument naming it when no decodable stream is found,
  /// std::runtime_error when the media plugin cannot be loaded.
  explicit VideoReader(const std::string& path);
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;

  /// The next frame: width * height * 3 bytes B G R, row 0 the top. False at the end.
  bool read(std::vector<std::uint8_t>* bgr, int* width, int* height);
  int declaredFrames() const;  ///< frame count the container declares (<= 0: unknown)
  double fps() const;          ///< frame rate the container declares (<= 0: unknown)

 private:
  std::unique_ptr<render::VideoSource> source_;
};

}  // namespace viz
