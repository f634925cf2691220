// The OSMesa half of render::GlRenderer (render/gl/gl_renderer.hpp), in the media plugin
// libslambot_media.so (render/gl/media_plugin.hpp): meshes, textures and the GL passes.
#include <GL/gl.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

#include "media/gl_backend.hpp"
#include "media/osmesa_context.hpp"
#include "render/gl/gl_renderer.hpp"
#include "render/gl/media_plugin.hpp"

namespace render {

// A triangle list with everything the colour pass needs; the id pass uses positions only.
struct GlMesh {
  std::uint16_t surface = kBackgroundSurface;
  std::vector<float> xyz;           // 3 per vertex, in the mesh's frame [m]
  std::vector<float> st;            // 2 per vertex, texture coordinates
  std::vector<std::uint8_t> shade;  // 3 per vertex, the baked shading as a grey colour
  double s_extent_m = 1.0;          // surface length that the texture's s in [0, 1) covers [m]
  double t_extent_m = 1.0;          // same along t [m]
  Eigen::Vector3d size{0, 0, 0};    // the solid's size when built (moving objects keep theirs)
  Solid::Shape shape = Solid::Shape::Box;

  int vertexCount() const { return static_cast<int>(xyz.size() / 3); }
};

namespace {

constexpr int kCylinderSegments = 64;  // silhouette within r (1 - cos(pi/64)) = 0.0012 r of the true circle

struct MeshBuilder {
  GlMesh* m;
  Eigen::Vector3d light;  // unit, towards the light
  double ambient;

  std::uint8_t shadeOf(const Eigen::Vector3d& n) const {
    const double s = ambient + (1.0 - ambient) * std::max(0.0, n.normalized().dot(light));
    return static_cast<std::uint8_t>(std::lround(std::clamp(s, 0.0, 1.0) * 255.0));
  }
  void vertex(const Eigen::Vector3d& p, double s, double t, const Eigen::Vector3d& n) {
    for (int k = 0; k < 3; ++k) m->xyz.push_back(static_cast<float>(p[k]));
    m->st.push_back(static_cast<float>(s));
    m->st.push_back(static_cast<float>(t));
    const std::uint8_t g = shadeOf(n);
    m->shade.insert(m->shade.end(), {g, g, g});
  }
  // A triangle wound counter-clockwise as seen from the side `outward` points to, so that
  // back-face culling (front = CCW) keeps exactly the faces turned to the camera.
  void triangle(const Eigen::Vector3d (&p)[3], const Eigen::Vector2d (&st)[3], const Eigen::Vector3d (&n)[3],
                const Eigen::Vector3d& outward) {
    int order[3] = {0, 1, 2};
    if ((p[1] - p[0]).cross(p[2] - p[0]).dot(outward) < 0.0) std::swap(order[1], order[2]);
    for (int k : order) vertex(p[k], st[k].x(), st[k].y(), n[k]);
  }
  // Quad a b c d (in order around its rim) with one normal.
  void quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d,
            const Eigen::Vector2d& sa, const Eigen::Vector2d& sb, const Eigen::Vector2d& sc,
            const Eigen::Vector2d& sd, const Eigen::Vector3d& n) {
    triangle({a, b, c}, {sa, sb, sc}, {n, n, n}, n);
    triangle({a, c, d}, {sa, sc, sd}, {n, n, n}, n);
  }
};

// A solid in its own frame: lateral faces and top (the bottom stands on the ground, never
// seen). Texture: s runs once around the perimeter (counter-clockwise seen from above,
// starting at the corner (+x/2, -y/2) of a box or at angle 0 of a cylinder), t from the
// ground to the top; the top face uses s = (x + x_half) / perimeter, t = (y + y_half) /
// height, i.e. the same texel size as the sides.
void buildSolid(const Solid& s, MeshBuilder& b) {
  GlMesh& m = *b.m;
  m.shape = s.shape;
  m.size = s.size;
  const double H = s.size.z();
  if (s.shape == Solid::Shape::Box) {
    const double hx = 0.5 * s.size.x(), hy = 0.5 * s.size.y();
    const double P = 2.0 * (s.size.x() + s.size.y());
    m.s_extent_m = P;
    m.t_extent_m = H;
    const Eigen::Vector2d corner[5] = {{hx, -hy}, {hx, hy}, {-hx, hy}, {-hx, -hy}, {hx, -hy}};
    double along = 0.0;
    for (int f = 0; f < 4; ++f) {
      const Eigen::Vector2d p0 = corner[f], p1 = corner[f + 1];
      const double len = (p1 - p0).norm();
      const Eigen::Vector2d dir = (p1 - p0) / len;
      const Eigen::Vector3d n(dir.y(), -dir.x(), 0.0);  // outward for a counter-clockwise walk
      const double s0 = along / P, s1 = (along + len) / P;
      b.quad({p0.x(), p0.y(), 0.0}, {p1.x(), p1.y(), 0.0}, {p1.x(), p1.y(), H}, {p0.x(), p0.y(), H}, {s0, 0.0},
             {s1, 0.0}, {s1, 1.0}, {s0, 1.0}, n);
      along += len;
    }
    auto top = [&](double x, double y) { return Eigen::Vector2d((x + hx) / P, (y + hy) / H); };
    b.quad({hx, -hy, H}, {hx, hy, H}, {-hx, hy, H}, {-hx, -hy, H}, top(hx, -hy), top(hx, hy), top(-hx, hy),
           top(-hx, -hy), Eigen::Vector3d::UnitZ());
  } else {
    const double r = s.size.x();
    const double P = 2.0 * M_PI * r;
    m.s_extent_m = P;
    m.t_extent_m = H;
    const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    for (int k = 0; k < kCylinderSegments; ++k) {
      const double a0 = 2.0 * M_PI * k / kCylinderSegments, a1 = 2.0 * M_PI * (k + 1) / kCylinderSegments;
      const Eigen::Vector3d n0(std::cos(a0), std::sin(a0), 0.0), n1(std::cos(a1), std::sin(a1), 0.0);
      const double s0 = static_cast<double>(k) / kCylinderSegments, s1 = static_cast<double>(k + 1) / kCylinderSegments;
      const Eigen::Vector3d outward = n0 + n1;
      // Smooth shading along the mantle: each vertex has its radial normal.
      b.triangle({r * n0, r * n1, r * n1 + H * up}, {Eigen::Vector2d(s0, 0), {s1, 0}, {s1, 1}}, {n0, n1, n1}, outward);
      b.triangle({r * n0, r * n1 + H * up, r * n0 + H * up}, {Eigen::Vector2d(s0, 0), {s1, 1}, {s0, 1}}, {n0, n1, n0},
                 outward);
      auto top = [&](const Eigen::Vector3d& p) { return Eigen::Vector2d((p.x() + r) / P, (p.y() + r) / H); };
      const Eigen::Vector3d c = H * up, e0 = r * n0 + H * up, e1 = r * n1 + H * up;
      b.triangle({c, e0, e1}, {top(c), top(e0), top(e1)}, {up, up, up}, up);
    }
  }
}

int powerOfTwoNear(double texels, int max_size) {
  // Nearest power of two in ratio, so that the texel size stays within a factor sqrt(2) of the asked one.
  const double l = std::round(std::log2(std::max(1.0, texels)));
  return std::clamp(1 << static_cast<int>(std::min(l, 30.0)), 8, max_size);
}

bool isPowerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

void loadMatrix(const Eigen::Matrix4d& M) { glLoadMatrixd(M.data()); }  // Eigen is column-major, like GL

}  // namespace

namespace {

class GlRendererImpl final : public GlBackend {
 public:
  GlRendererImpl(const slam::Pinhole& camera, const std::vector<Solid>& static_solids, const GlRendererOptions& options);
  ~GlRendererImpl() override;
  void render(const Scene& scene, RenderedImage* out, const RenderPasses& passes) override;
  void setTexture(std::uint16_t surface, const SurfaceTexture& texture) override;
  const std::string& glDescription() const override;

 private:
  using Mesh = GlMesh;
  Mesh& objectMesh(const Solid& s);
  unsigned textureFor(std::uint16_t surface, double s_extent_m, double t_extent_m);
  void uploadTexture(std::uint16_t surface, const SurfaceTexture& texture);
  void draw(const Scene& scene, bool id_pass);

  GlRendererOptions options_;
  slam::Pinhole camera_;
  std::unique_ptr<OsMesaContext> context_;
  std::vector<Mesh> static_meshes_;           // ground first, then the static solids
  std::map<int, Mesh> object_meshes_;         // moving object index -> mesh in its solid frame
  std::map<std::uint16_t, unsigned> textures_;  // surface id -> GL texture name
  std::vector<std::uint8_t> readback_;        // GL rows, bottom first
  std::vector<std::uint32_t> depth_readback_;
};

GlRendererImpl::GlRendererImpl(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
                       const GlRendererOptions& options)
    : options_(options), camera_(camera) {
  if (!(options.near_m > 0.0 && options.far_m > options.near_m))
    throw std::invalid_argument("GlRenderer: need 0 < near_m < far_m");
  if (!isPowerOfTwo(options.max_texture_size)) throw std::invalid_argument("GlRenderer: max_texture_size must be a power of two");
  context_ = std::make_unique<OsMesaContext>(camera.width, camera.height, options.depth_bits);

  const Eigen::Vector3d light = options.light_dir.normalized();
  // The ground: one square of two triangles, textured in world (x, y).
  {
    Mesh g;
    g.surface = kGroundSurface;
    const double e = options.ground_half_extent_m;
    const Eigen::Vector2d o = options.ground_texture_origin_m, sz = options.ground_texture_size_m;
    g.s_extent_m = sz.x();
    g.t_extent_m = sz.y();
    MeshBuilder b{&g, light, options.ambient};
    auto st = [&](double x, double y) { return Eigen::Vector2d((x - o.x()) / sz.x(), (y - o.y()) / sz.y()); };
    b.quad({-e, -e, 0}, {e, -e, 0}, {e, e, 0}, {-e, e, 0}, st(-e, -e), st(e, -e), st(e, e), st(-e, e),
           Eigen::Vector3d::UnitZ());
    static_meshes_.push_back(std::move(g));
  }
  // Static solids in world coordinates, drawn with the camera's modelview alone.
  for (std::size_t i = 0; i < static_solids.size(); ++i) {
    Mesh m;
    m.surface = staticSurface(static_cast<int>(i));
    MeshBuilder b{&m, light, options.ambient};
    buildSolid(static_solids[i], b);
    for (std::size_t k = 0; k < m.xyz.size(); k += 3) {
      const Eigen::Vector3d p(m.xyz[k], m.xyz[k + 1], m.xyz[k + 2]);
      const Eigen::Vector3d q = static_solids[i].T_ws.R * p + static_solids[i].T_ws.t;
      for (int c = 0; c < 3; ++c) m.xyz[k + c] = static_cast<float>(q[c]);
    }
    static_meshes_.push_back(std::move(m));
  }
  if (static_solids.size() + kFirstStaticSurface >= kFirstObjectSurface)
    throw std::invalid_argument("GlRenderer: too many static solids for the id encoding");

  // Fixed state: nothing that mixes neighbouring pixels or depends on the order of drawing
  // beyond the depth test, so both passes are exact and repeatable.
  glViewport(0, 0, camera.width, camera.height);
  glDisable(GL_DITHER);
  glDisable(GL_LIGHTING);
  glDisable(GL_BLEND);
  glDisable(GL_FOG);
  glDisable(GL_ALPHA_TEST);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_CULL_FACE);
  glCullFace(GL_BACK);
  glFrontFace(GL_CCW);
  glHint(GL_PERSPECTIVE_CORRECTION_HINT, GL_NICEST);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
  glEnableClientState(GL_VERTEX_ARRAY);
  throwOnGlError("GlRenderer: GL state setup");
}

GlRendererImpl::~GlRendererImpl() {
  if (!context_) return;
  try {
    context_->makeCurrent();
    for (auto& [surface, name] : textures_) {
      const GLuint n = name;
      glDeleteTextures(1, &n);
    }
  } catch (...) {
    // The context goes away with its textures anyway.
  }
}

const std::string& GlRendererImpl::glDescription() const { return context_->description(); }

void GlRendererImpl::uploadTexture(std::uint16_t surface, const SurfaceTexture& tex) {
  if (!isPowerOfTwo(tex.width) || !isPowerOfTwo(tex.height) ||
      tex.rgb.size() != static_cast<std::size_t>(tex.width) * tex.height * 3)
    throw std::invalid_argument("GlRenderer::setTexture: texture sides must be powers of two with width*height*3 bytes");
  context_->makeCurrent();
  GLuint name = 0;
  const auto it = textures_.find(surface);
  if (it != textures_.end()) {
    name = it->second;
  } else {
    glGenTextures(1, &name);
    textures_[surface] = name;
  }
  glBindTexture(GL_TEXTURE_2D, name);
  const GLint wrap = tex.repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, options_.mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB8, tex.width, tex.height, 0, GL_RGB, GL_UNSIGNED_BYTE, tex.rgb.data());
  int levels = 1;
  if (options_.mipmaps) {
    SurfaceTexture level = tex;
    while (level.width > 1 || level.height > 1) {
      level = halveTexture(level);
      glTexImage2D(GL_TEXTURE_2D, levels++, GL_RGB8, level.width, level.height, 0, GL_RGB, GL_UNSIGNED_BYTE,
                   level.rgb.data());
    }
  }
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, levels - 1);
  throwOnGlError("GlRenderer: texture upload");
}

void GlRendererImpl::setTexture(std::uint16_t surface, const SurfaceTexture& texture) { uploadTexture(surface, texture); }

unsigned GlRendererImpl::textureFor(std::uint16_t surface, double s_extent_m, double t_extent_m) {
  const auto it = textures_.find(surface);
  if (it != textures_.end()) return it->second;
  // One stream per surface, named by what it is, so adding a surface leaves the others' texels.
  std::string stream = "texture/ground";
  if (surface >= kFirstObjectSurface)
    stream = "texture/object/" + std::to_string(surfaceObject(surface));
  else if (surface >= kFirstStaticSurface)
    stream = "texture/static/" + std::to_string(surface - kFirstStaticSurface);
  slam::Rng rng(options_.texture_seed, 0, stream);
  const int w = powerOfTwoNear(s_extent_m * options_.texels_per_m, options_.max_texture_size);
  const int h = powerOfTwoNear(t_extent_m * options_.texels_per_m, options_.max_texture_size);
  uploadTexture(surface, cornerPattern(w, h, rng, options_.pattern));
  return textures_.at(surface);
}

GlRendererImpl::Mesh& GlRendererImpl::objectMesh(const Solid& s) {
  auto it = object_meshes_.find(s.object);
  if (it != object_meshes_.end() && it->second.size == s.size && it->second.shape == s.shape) return it->second;
  Mesh m;
  m.surface = objectSurface(s.object);
  MeshBuilder b{&m, options_.light_dir.normalized(), options_.ambient};
  buildSolid(s, b);
  return object_meshes_[s.object] = std::move(m);
}

void GlRendererImpl::draw(const Scene& scene, bool id_pass) {
  glMatrixMode(GL_PROJECTION);
  loadMatrix(glProjection(scene.camera, options_.near_m, options_.far_m));
  glMatrixMode(GL_MODELVIEW);
  // World to camera: p_c = R_wc^T (p_w - t_wc).
  Eigen::Matrix4d T_cw = Eigen::Matrix4d::Identity();
  T_cw.topLeftCorner<3, 3>() = scene.T_wc.R.transpose();
  T_cw.topRightCorner<3, 1>() = -scene.T_wc.R.transpose() * scene.T_wc.t;
  loadMatrix(T_cw);

  if (id_pass) {
    glDisable(GL_TEXTURE_2D);
    glShadeModel(GL_FLAT);
    glDisableClientState(GL_TEXTURE_COORD_ARRAY);
    glDisableClientState(GL_COLOR_ARRAY);
  } else {
    glEnable(GL_TEXTURE_2D);
    glShadeModel(GL_SMOOTH);
    glEnableClientState(GL_TEXTURE_COORD_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
  }
  auto drawMesh = [&](Mesh& m) {
    if (id_pass) {
      // The id in red (low byte) and green (high byte); 8-bit channels hold k/255 exactly.
      glColor4ub(static_cast<GLubyte>(m.surface & 0xff), static_cast<GLubyte>(m.surface >> 8), 0, 255);
    } else {
      glBindTexture(GL_TEXTURE_2D, textureFor(m.surface, m.s_extent_m, m.t_extent_m));
      glTexCoordPointer(2, GL_FLOAT, 0, m.st.data());
      glColorPointer(3, GL_UNSIGNED_BYTE, 0, m.shade.data());
    }
    glVertexPointer(3, GL_FLOAT, 0, m.xyz.data());
    glDrawArrays(GL_TRIANGLES, 0, m.vertexCount());
  };
  for (Mesh& m : static_meshes_) drawMesh(m);
  for (const Solid& s : scene.solids) {
    if (s.object < 0) continue;
    if (s.object + kFirstObjectSurface > 0xffff) throw std::invalid_argument("GlRenderer: object index too large");
    glPushMatrix();
    loadMatrix(T_cw * s.T_ws.matrix());
    drawMesh(objectMesh(s));
    glPopMatrix();
  }
}

void GlRendererImpl::render(const Scene& scene, RenderedImage* out, const RenderPasses& passes) {
  const int W = camera_.width, H = camera_.height;
  if (scene.camera.width != W || scene.camera.height != H)
    throw std::invalid_argument("GlRenderer::render: scene camera is " + std::to_string(scene.camera.width) + " x " +
                                std::to_string(scene.camera.height) + ", the renderer's context " +
                                std::to_string(W) + " x " + std::to_string(H));
  context_->makeCurrent();
  out->width = W;
  out->height = H;
  const std::size_t n = static_cast<std::size_t>(W) * H;

  auto readDepth = [&]() {
    depth_readback_.resize(n);
    glReadPixels(0, 0, W, H, GL_DEPTH_COMPONENT, GL_UNSIGNED_INT, depth_readback_.data());
    out->depth_m.resize(n);
    const double scale = 1.0 / 4294967295.0;
    for (int j = 0; j < H; ++j) {
      const std::uint32_t* src = &depth_readback_[static_cast<std::size_t>(H - 1 - j) * W];
      float* dst = &out->depth_m[static_cast<std::size_t>(j) * W];
      for (int i = 0; i < W; ++i)
        dst[i] = src[i] == 0xffffffffu ? std::numeric_limits<float>::infinity()
                                       : static_cast<float>(depthFromWindow(src[i] * scale, options_.near_m, options_.far_m));
    }
  };

  if (passes.colour) {
    const Eigen::Vector3d& bg = options_.background_rgb;
    glClearColor(static_cast<float>(bg.x()), static_cast<float>(bg.y()), static_cast<float>(bg.z()), 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    draw(scene, false);
    readback_.resize(n * 3);
    glReadPixels(0, 0, W, H, GL_RGB, GL_UNSIGNED_BYTE, readback_.data());
    out->rgb.resize(n * 3);
    // GL rows count from the bottom, image rows from the top.
    for (int j = 0; j < H; ++j)
      std::copy_n(&readback_[static_cast<std::size_t>(H - 1 - j) * W * 3], static_cast<std::size_t>(W) * 3,
                  &out->rgb[static_cast<std::size_t>(j) * W * 3]);
    if (passes.depth) readDepth();
  } else {
    out->rgb.clear();
  }
  // The id draw also gives the depth when there is no colour pass.
  if (passes.id || (passes.depth && !passes.colour)) {
    glClearColor(0.0f, 0.0f, 0.0f, 0.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    draw(scene, true);
    if (passes.id) {
      readback_.resize(n * 4);
      glReadPixels(0, 0, W, H, GL_RGBA, GL_UNSIGNED_BYTE, readback_.data());
      out->id.resize(n);
      for (int j = 0; j < H; ++j) {
        const std::uint8_t* src = &readback_[static_cast<std::size_t>(H - 1 - j) * W * 4];
        std::uint16_t* dst = &out->id[static_cast<std::size_t>(j) * W];
        for (int i = 0; i < W; ++i) dst[i] = static_cast<std::uint16_t>(src[4 * i] | (src[4 * i + 1] << 8));
      }
    }
    if (passes.depth && !passes.colour) readDepth();
  }
  if (!passes.id) out->id.clear();
  if (!passes.depth) out->depth_m.clear();
  throwOnGlError("GlRenderer::render");
}

}  // namespace

std::unique_ptr<GlBackend> makeGlBackend(const slam::Pinhole& camera, const std::vector<Solid>& static_solids,
                                         const GlRendererOptions& options) {
  return std::make_unique<GlRendererImpl>(camera, static_solids, options);
}

}  // namespace render
