#pragma once
// An off-screen OpenGL context on Mesa's software rasteriser (OSMesa): no display, no X,
// no GPU. It owns the RGBA colour buffer it draws into and has a depth buffer; the
// renderer reads its passes back with glReadPixels. Failures throw std::runtime_error
// naming the call that failed.

#include <cstdint>
#include <string>
#include <vector>

namespace render {

class OsMesaContext {
 public:
  /// Create a compatibility-profile context with an RGBA colour buffer of width x height
  /// pixels and a depth buffer of at least `depth_bits` bits (16, 24 or 32), and make it
  /// current on the calling thread. Throws std::runtime_error if OSMesa refuses.
  OsMesaContext(int width, int height, int depth_bits = 24);
  ~OsMesaContext();
  OsMesaContext(const OsMesaContext&) = delete;
  OsMesaContext& operator=(const OsMesaContext&) = delete;

  /// Make this context current on the calling thread (a context is current on one thread
  /// at a time; each renderer calls this before drawing). Throws if OSMesa refuses.
  void makeCurrent();

  int width() const { return width_; }
  int height() const { return height_; }
  /// Depth bits the context actually got (GL_DEPTH_BITS).
  int depthBits() const { return depth_bits_; }
  /// GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits); 4.5 (Compatibility Profile) Mesa 22.3.6".
  const std::string& description() const { return description_; }

 private:
  void* ctx_ = nullptr;  // OSMesaContext, kept opaque so that users need no GL headers
  int width_ = 0;
  int height_ = 0;
  int depth_bits_ = 0;
  std::string description_;
  std::vector<std::uint8_t> buffer_;  // RGBA, the colour buffer OSMesa draws into
};

/// Throws std::runtime_error("<what>: GL error 0x...") if glGetError() reports an error
/// (clearing all pending errors). A current context is required.
void throwOnGlError(const char* what);

}  // namespace render
