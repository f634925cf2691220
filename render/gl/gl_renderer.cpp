// render::GlRenderer's public half: the projection and depth mappings, pixelTruth, and the
// forwarding to the OSMesa implementation in the media plugin (media/gl_backend.cpp), loaded
// on the first renderer (render/gl/media_plugin.hpp).
#include "render/gl/gl_renderer.hpp"

#include <cassert>
#include <cmath>
#include <stdexcept>

#include "render/gl/media_plugin.hpp"

namespace render {

Eigen::Matrix4d glProjection(const slam::Pinhole& c, double n, double f) {
  // Window x = u + 0.5 = fx x/z + cx + 0.5 and window y = H - (v + 0.5) with v = fy y/z + cy;
  // NDC = 2 window / size - 1, times w_clip = z. Depth: z_ndc = (f + n)/(f - n) - 2 f n / ((f - n) z).
  const double W = c.width, H = c.height;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();
  P(0, 0) = 2.0 * c.fx / W;
  P(0, 2) = (2.0 * c.cx + 1.0 - W) / W;
  P(1, 1) = -2.0 * c.fy / H;
  P(1, 2) = (H - 1.0 - 2.0 * c.cy) / H;
  P(2, 2) = (f + n) / (f - n);
  P(2, 3) = -2.0 * f * n / (f - n);
  P(3, 2) = 1.0;
  return P;
}

double depthFromWindow(double d, double n, double f) { return n * f / (f - d * (f - n)); }

GlRenderer::GlRenderer(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
                       const GlRendererOptions& options)
    : options_(options), backend_(mediaPlugin().makeRenderer(camera, static_solids, options)) {}

GlRenderer::~GlRenderer() = default;

void GlRenderer::render(const Scene& scene, RenderedImage* out, const RenderPasses& passes) {
  backend_->render(scene, out, passes);
}

RenderedImage GlRenderer::render(const Scene& scene, const RenderPasses& passes) {
  RenderedImage img;
  render(scene, &img, passes);
  return img;
}

void GlRenderer::setTexture(std::uint16_t surface, const SurfaceTexture& texture) {
  backend_->setTexture(surface, texture);
}

const std::string& GlRenderer::glDescription() const { return backend_->glDescription(); }

bool pixelTruth(const RenderedImage& image, const slam::Pinhole& camera, const slam::SE3& T_wc,
                const Eigen::Vector2d& uv, Eigen::Vector3d* p_w, int* surface_id) {
  assert(image.width == camera.width && image.height == camera.height);
  assert(image.depth_m.size() == image.id.size() && !image.id.empty());
  if (!slam::inImage(camera, uv)) return false;
  const int iu = static_cast<int>(std::floor(uv.x() + 0.5)), iv = static_cast<int>(std::floor(uv.y() + 0.5));
  const std::uint16_t id = image.id[image.index(iu, iv)];
  if (id == kBackgroundSurface) return false;
  double z = image.depth_m[image.index(iu, iv)];
  if (!std::isfinite(z)) return false;
  // Bilinear in inverse depth over the four surrounding pixel centres of the same surface.
  const int i0 = static_cast<int>(std::floor(uv.x())), j0 = static_cast<int>(std::floor(uv.y()));
  if (i0 >= 0 && j0 >= 0 && i0 + 1 < image.width && j0 + 1 < image.height) {
    const double a = uv.x() - i0, b = uv.y() - j0;
    double inv = 0.0;
    bool same = true;
    for (int dj = 0; dj < 2 && same; ++dj)
      for (int di = 0; di < 2 && same; ++di) {
        const std::size_t k = image.index(i0 + di, j0 + dj);
        same = image.id[k] == id && std::isfinite(image.depth_m[k]);
        if (same) inv += (di ? a : 1.0 - a) * (dj ? b : 1.0 - b) / image.depth_m[k];
      }
    if (same && inv > 0.0) z = 1.0 / inv;
  }
  const Eigen::Vector3d p_c = slam::backProject(camera, uv) * z;
  if (p_w) *p_w = T_wc.R * p_c + T_wc.t;
  if (surface_id) *surface_id = id;
  return true;
}

}  // namespace render
