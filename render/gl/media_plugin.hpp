#pragma once
// The media plugin: the code that needs OSMesa (off-screen rendering), OpenCV's imgcodecs (PNG
// files) or OpenCV's videoio (video files) is built as the shared library libslambot_media.so
// (media/) and loaded by mediaPlugin() the first time one of them is used. A process that renders
// nothing and reads or writes no image or video never loads those libraries, whose own
// initialisation is most of a start-up (docs/results.md, "Start-up time"). The public classes
// (render::GlRenderer, viz::VideoWriter, viz::VideoReader, viz::write*Png) keep their
// interfaces and call through this one.
//
// Where the library is looked for, first found wins:
//   1. the file named by the environment variable SLAMBOT_MEDIA_LIBRARY, if set (then no other);
//   2. next to the program or shared object the caller is in (the build tree's slambot), then
//      ../lib/slambot/ from there (an install tree's bin/), and the lib/slambot/ of an install
//      tree's Python package;
//   3. the build tree it was built in, then the install prefix it was configured for.
// It must come from the same build as the caller: the two compare their version strings.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/gl/gl_renderer.hpp"

namespace render {

/// An off-screen renderer (GlRenderer's implementation, in the plugin).
class GlBackend {
 public:
  virtual ~GlBackend();
  virtual void render(const Scene& scene, RenderedImage* out, const RenderPasses& passes) = 0;
  virtual void setTexture(std::uint16_t surface, const SurfaceTexture& texture) = 0;
  virtual const std::string& glDescription() const = 0;
};

/// An open video file being written (viz::VideoWriter's encoder).
class VideoSink {
 public:
  virtual ~VideoSink();
  /// One frame, width * height * 3 bytes R G B, row 0 the top.
  virtual void write(const std::uint8_t* rgb) = 0;
  /// Finish the file (writes its index); the sink takes no frame after it.
  virtual void release() = 0;
};

/// An open video file being read (viz::VideoReader's decoder).
class VideoSource {
 public:
  virtual ~VideoSource();
  /// The next frame as B G R bytes, row 0 the top; false at the end of the stream.
  virtual bool read(std::vector<std::uint8_t>* bgr, int* width, int* height) = 0;
  virtual int declaredFrames() const = 0;  ///< frame count in the container (<= 0: unknown)
  virtual double fps() const = 0;          ///< frame rate in the container (<= 0: unknown)
};

class MediaPlugin {
 public:
  virtual ~MediaPlugin();
  /// Throws std::runtime_error if OSMesa cannot give the context.
  virtual std::unique_ptr<GlBackend> makeRenderer(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
                                                  const GlRendererOptions& options) const = 0;
  /// An 8-bit (bytes_per_sample 1) or 16-bit (2) PNG of 1 (grey) or 3 (R G B) channels, encoded
  /// as cv::imwrite does by default. Throws std::runtime_error naming path when it fails.
  virtual void writePng(const std::string& path, int width, int height, int channels, int bytes_per_sample,
                        const void* data) const = 0;
  /// A Motion-JPEG AVI at path (OpenCV's own encoder); null if it cannot be opened.
  virtual std::unique_ptr<VideoSink> openVideoWriter(const std::string& path, int width, int height, double fps,
                                                     int jpeg_quality) const = 0;
  /// A video file decoded by OpenCV with FFmpeg; null if it cannot be opened.
  virtual std::unique_ptr<VideoSource> openVideoReader(const std::string& path) const = 0;
};

/// The plugin, loaded on the first call (thread-safe). Throws std::runtime_error saying where
/// it looked and why each place failed.
const MediaPlugin& mediaPlugin();

/// Whether mediaPlugin() has loaded it in this process (tests: a verb that needs no media
/// must not).
bool mediaPluginLoaded();

/// The file mediaPlugin() loaded, empty before.
std::string mediaPluginPath();

}  // namespace render

/// The plugin's one exported symbol: its MediaPlugin, or null (with *error set) when `version`
/// is not the version it was built as.
extern "C" const render::MediaPlugin* slambot_media_plugin(const char* version, const char** error);
