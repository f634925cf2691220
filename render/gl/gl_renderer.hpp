#pragma once
// render::GlRenderer: images of a render::Scene from an off-screen OpenGL context (OSMesa):
// a colour image of textured surfaces, metric depth along the optical axis, and an id pass
// telling which surface (ground, wall, obstacle, moving object) each pixel shows. The GL
// projection is built from the pinhole intrinsics so that a rendered point lands where
// slam::project puts it (pixel centres at integer coordinates). pixelTruth turns a pixel
// into its world point and surface, the truth for image features. docs/rendering.md.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "render/gl/surface_texture.hpp"
#include "render/scene.hpp"
#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/se3.hpp"

namespace render {

class GlBackend;  // render/gl/media_plugin.hpp

/// Surface ids of the id pass, one per pixel: 0 background (nothing within the far plane),
/// 1 the ground plane z = 0, 2 + i the i-th static solid (walls, then obstacles, as
/// sim::World lists them), 0x8000 + k the k-th moving object. Every face of a solid has
/// the solid's id.
constexpr std::uint16_t kBackgroundSurface = 0;
constexpr std::uint16_t kGroundSurface = 1;
constexpr std::uint16_t kFirstStaticSurface = 2;
constexpr std::uint16_t kFirstObjectSurface = 0x8000;

/// Surface id of the i-th static solid.
constexpr std::uint16_t staticSurface(int i) { return static_cast<std::uint16_t>(kFirstStaticSurface + i); }
/// Surface id of the moving object k.
constexpr std::uint16_t objectSurface(int k) { return static_cast<std::uint16_t>(kFirstObjectSurface + k); }
/// Moving-object index shown by a surface id, -1 for the background, ground and static solids.
constexpr int surfaceObject(std::uint16_t id) { return id >= kFirstObjectSurface ? id - kFirstObjectSurface : -1; }

/// One rendered frame. Row 0 is the top image row (v = 0); pixel (u, v) is element v width + u.
struct RenderedImage {
  int width = 0;                      ///< [px]
  int height = 0;                     ///< [px]
  std::vector<std::uint8_t> rgb;      ///< colour, 3 bytes per pixel (R, G, B)
  /// Depth along the optical axis (camera z) of the surface at the pixel centre [m];
  /// +infinity where the pixel shows the background.
  std::vector<float> depth_m;
  std::vector<std::uint16_t> id;      ///< surface id per pixel (kGroundSurface, staticSurface(i), ...)

  std::size_t index(int u, int v) const { return static_cast<std::size_t>(v) * width + u; }
};

struct GlRendererOptions {
  double near_m = 0.05;               ///< near clipping plane, along the optical axis [m]; typical 0.02-0.1
  double far_m = 100.0;               ///< far clipping plane [m]; nothing farther is drawn; typical 50-200
  int depth_bits = 24;                ///< depth buffer bits asked of OSMesa (16, 24 or 32); typical 24
  std::uint64_t texture_seed = 0;     ///< seed of the texture streams; the scenario's seed in the CLI
  double texels_per_m = 64.0;         ///< texel density of the procedural textures [1/m]; typical 32-128
  int max_texture_size = 2048;        ///< largest texture side [texels]; longer surfaces get coarser texels
  double ground_half_extent_m = 40.0; ///< the ground is the square |x|, |y| <= this on z = 0 [m]
  /// The ground texture covers [origin, origin + size] of the ground plane once (repeating
  /// beyond it unless the texture says otherwise) [m].
  Eigen::Vector2d ground_texture_origin_m{0.0, 0.0};
  Eigen::Vector2d ground_texture_size_m{16.0, 16.0};  ///< [m]; see ground_texture_origin_m
  bool mipmaps = true;                ///< trilinear filtering (true) or bilinear without mipmaps
  Eigen::Vector3d background_rgb{0.55, 0.62, 0.72};    ///< colour where nothing is drawn [0, 1]
  /// Direction towards the light in each solid's own frame (and in the world for the ground),
  /// for the fixed per-face shading baked into the vertex colours; need not be unit.
  Eigen::Vector3d light_dir{0.3, 0.5, 0.8};
  double ambient = 0.45;              ///< shading factor of a face turned away from the light [0, 1]
  PatternOptions pattern;             ///< the procedural pattern of every surface
};

/// Which buffers render() fills.
struct RenderPasses {
  bool colour = true;                 ///< RenderedImage::rgb
  bool depth = true;                  ///< RenderedImage::depth_m (read after the colour pass, else after the id draw)
  bool id = true;                     ///< RenderedImage::id (a second draw, flat ids)
};

class GlRenderer {
 public:
  /// An off-screen context of the camera's image size and the static geometry: the ground
  /// and `static_solids` (walls and obstacles; object == -1), with their textures. Throws
  /// std::runtime_error if OSMesa cannot give the context or the media plugin that holds
  /// the OSMesa code cannot be loaded (render/gl/media_plugin.hpp).
  GlRenderer(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
             const GlRendererOptions& options = {});
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  /// Render the scene: the static geometry given at construction and the scene's moving
  /// solids (object >= 0; its static solids are ignored), seen by scene.camera at
  /// scene.T_wc. The camera's image size must be the one given at construction
  /// (std::invalid_argument otherwise). Reuses out's buffers.
  void render(const Scene& scene, RenderedImage* out, const RenderPasses& passes = {});
  RenderedImage render(const Scene& scene, const RenderPasses& passes = {});

  /// Replace the texture of a surface (kGroundSurface, staticSurface(i) or objectSurface(k));
  /// sides must be powers of two (std::invalid_argument otherwise).
  void setTexture(std::uint16_t surface, const SurfaceTexture& texture);

  /// OSMesa's renderer and GL version, e.g. "llvmpipe (LLVM 15.0.6, 256 bits); 4.5 ...".
  const std::string& glDescription() const;
  const GlRendererOptions& options() const { return options_; }

 private:
  GlRendererOptions options_;
  std::unique_ptr<GlBackend> backend_;  // OSMesa's half, in the media plugin (media/gl_backend.cpp)
};

/// Column-major OpenGL projection matrix taking camera-frame points (x right, y down, z
/// forward) to clip coordinates, for a viewport of the full image: a point projects to GL
/// window coordinates (u + 0.5, height - (v + 0.5)) with (u, v) = slam::project(camera, p_c),
/// and window depth 0 at z = near, 1 at z = far. Derivation in docs/rendering.md.
Eigen::Matrix4d glProjection(const slam::Pinhole& camera, double near_m, double far_m);

/// Depth along the optical axis [m] from a window depth d in [0, 1] of glProjection.
double depthFromWindow(double d, double near_m, double far_m);

/// The world point and surface seen at image point uv [px]: the surface id of the nearest
/// pixel and, on the ray through uv, the depth of that surface at uv. The depth is
/// interpolated bilinearly in inverse depth from the four pixel centres around uv when they
/// all show the same surface (exact on a planar face up to the depth buffer's resolution,
/// since 1/z is affine in the image over a plane); otherwise the nearest pixel's depth is
/// used, which errs by the depth change over half a pixel. False (outputs untouched) when
/// uv is outside the image or shows the background. `camera` and `T_wc` must be those of
/// the rendered scene.
bool pixelTruth(const RenderedImage& image, const slam::Pinhole& camera, const slam::SE3& T_wc,
                const Eigen::Vector2d& uv, Eigen::Vector3d* p_w, int* surface_id);

}  // namespace render
