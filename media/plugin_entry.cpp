// libslambot_media.so's entry point (render/gl/media_plugin.hpp): the plugin object, handed
// out only to a caller of the same slambot version, since the two share C++ types.
#include <cstring>
#include <string>

#include "media/gl_backend.hpp"
#include "media/image_codecs.hpp"
#include "media/video_io.hpp"
#include "slambot_version.inc"  // SLAMBOT_VERSION

namespace render {
namespace {

class Plugin final : public MediaPlugin {
 public:
  std::unique_ptr<GlBackend> makeRenderer(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
                                          const GlRendererOptions& options) const override {
    return makeGlBackend(camera, static_solids, options);
  }
  void writePng(const std::string& path, int width, int height, int channels, int bytes_per_sample,
                const void* data) const override {
    writePngFile(path, width, height, channels, bytes_per_sample, data);
  }
  std::unique_ptr<VideoSink> openVideoWriter(const std::string& path, int width, int height, double fps,
                                             int jpeg_quality) const override {
    return openMjpegWriter(path, width, height, fps, jpeg_quality);
  }
  std::unique_ptr<VideoSource> openVideoReader(const std::string& path) const override {
    return openFfmpegReader(path);
  }
};

}  // namespace
}  // namespace render

extern "C" __attribute__((visibility("default"))) const render::MediaPlugin* slambot_media_plugin(const char* version,
                                                                                                const char** error) {
  static const render::Plugin plugin;
  static std::string why;
  if (!version || std::strcmp(version, SLAMBOT_VERSION) != 0) {
    why = std::string("built as slambot ") + SLAMBOT_VERSION + ", the caller is " + (version ? version : "(none)") +
          " (the two must come from one build)";
    if (error) *error = why.c_str();
    return nullptr;
  }
  return &plugin;
}
