#include "media/osmesa_context.hpp"

#include <GL/osmesa.h>

#include <cstdio>
#include <stdexcept>

namespace render {

void throwOnGlError(const char* what) {
  GLenum first = glGetError();
  if (first == GL_NO_ERROR) return;
  // Drain the queue so that the next check reports only new errors.
  for (int i = 0; i < 16 && glGetError() != GL_NO_ERROR; ++i) {
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, ": GL error 0x%04x", static_cast<unsigned>(first));
  throw std::runtime_error(std::string(what) + buf);
}

OsMesaContext::OsMesaContext(int width, int height, int depth_bits) : width_(width), height_(height) {
  if (width <= 0 || height <= 0)
    throw std::runtime_error("OSMesa context: image size " + std::to_string(width) + " x " +
                             std::to_string(height) + " is not positive");
  // No stencil, no accumulation buffer: the renderer needs colour and depth only.
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, depth_bits, 0, 0, nullptr);
  if (ctx == nullptr)
    throw std::runtime_error("OSMesaCreateContextExt(OSMESA_RGBA, depth " + std::to_string(depth_bits) +
                             " bits) failed (is libOSMesa's software driver, llvmpipe or softpipe, installed?)");
  ctx_ = ctx;
  buffer_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4u, 0);
  try {
    makeCurrent();
    GLint max_size[2] = {0, 0};
    OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_size[0]);
    OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_size[1]);
    if ((max_size[0] > 0 && width > max_size[0]) || (max_size[1] > 0 && height > max_size[1]))
      throw std::runtime_error("OSMesa context: image size " + std::to_string(width) + " x " + std::to_string(height) +
                               " exceeds the maximum " + std::to_string(max_size[0]) + " x " +
                               std::to_string(max_size[1]));
    GLint bits = 0;
    glGetIntegerv(GL_DEPTH_BITS, &bits);
    depth_bits_ = bits;
    if (bits < depth_bits)
      throw std::runtime_error("OSMesa context: asked for a " + std::to_string(depth_bits) + "-bit depth buffer, got " +
                               std::to_string(bits));
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const char* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    description_ = std::string(renderer ? renderer : "?") + "; " + (version ? version : "?");
    throwOnGlError("OSMesa context setup");
  } catch (...) {
    OSMesaDestroyContext(ctx);
    ctx_ = nullptr;
    throw;
  }
}

OsMesaContext::~OsMesaContext() {
  if (ctx_ != nullptr) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

void OsMesaContext::makeCurrent() {
  if (OSMesaGetCurrentContext() == static_cast<OSMesaContext>(ctx_)) return;
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE, width_, height_))
    throw std::runtime_error("OSMesaMakeCurrent(" + std::to_string(width_) + " x " + std::to_string(height_) +
                             " RGBA buffer) failed");
}

}  // namespace render
