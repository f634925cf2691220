// The off-screen renderer: the GL projection against slam::project (algebraically and end to
// end through a rendered chessboard found by OpenCV), metric depth, the id pass, determinism
// and the pixel truth lookup. Headless: OSMesa needs no display.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "render/gl/gl_renderer.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "slam/geometry/so3.hpp"

namespace {

// Camera at `eye` looking at `target`, image x horizontal (OpenCV frame: y down).
slam::SE3 lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized();
  slam::SE3 T;
  T.R.col(0) = x;
  T.R.col(1) = z.cross(x);
  T.R.col(2) = z;
  T.t = eye;
  return T;
}

slam::Pinhole oddCamera() {
  // Deliberately not centred and not square, so that a transposed or mis-signed term shows.
  slam::Pinhole c;
  c.fx = 520.3;
  c.fy = 507.9;
  c.cx = 311.2;
  c.cy = 247.6;
  return c;
}

// The chessboard on the ground: squares of 64 mm (32 texels of 2 mm), 10 x 8 of them,
// centred on the world origin, white around; the texture covers [-0.512, 0.512]^2 m once.
constexpr int kTexels = 512;
constexpr double kTexel = 0.002;
constexpr int kSquare = 32, kSquaresX = 10, kSquaresY = 8;
constexpr int kBoardX0 = (kTexels - kSquare * kSquaresX) / 2, kBoardY0 = (kTexels - kSquare * kSquaresY) / 2;

// Black and white squares whose edges ramp linearly over 4 texels, symmetric about the
// square boundaries (as a lens would blur them), so that the corner finder sees smooth
// saddles at the true corners rather than one-pixel steps whose phase biases it.
render::SurfaceTexture chessboardTexture() {
  render::SurfaceTexture t;
  t.width = t.height = kTexels;
  t.repeat = false;
  t.rgb.assign(static_cast<std::size_t>(kTexels) * kTexels * 3, 255);
  const double ramp = 2.0;  // half-width of an edge [texels]
  auto smoothSign = [&](double x) {  // sign of sin(pi x / kSquare), ramping near its zeros
    const double d = std::abs(x - kSquare * std::round(x / kSquare));
    const double sign = std::fmod(std::floor(x / kSquare), 2.0) == 0.0 ? 1.0 : -1.0;
    return sign * std::min(1.0, d / ramp);
  };
  for (int j = 0; j < kSquaresY * kSquare; ++j)
    for (int i = 0; i < kSquaresX * kSquare; ++i) {
      const double v = 0.5 - 0.5 * smoothSign(i + 0.5) * smoothSign(j + 0.5);  // texel centres
      for (int c = 0; c < 3; ++c)
        t.rgb[3 * (static_cast<std::size_t>(kBoardY0 + j) * kTexels + kBoardX0 + i) + c] =
            static_cast<std::uint8_t>(std::lround(255.0 * v));
    }
  return t;
}

// Inner corners of the board in the world, row by row.
std::vector<Eigen::Vector3d> chessboardCorners() {
  std::vector<Eigen::Vector3d> p;
  const double origin = -0.5 * kTexels * kTexel;
  for (int j = 1; j < kSquaresY; ++j)
    for (int i = 1; i < kSquaresX; ++i)
      p.emplace_back(origin + (kBoardX0 + i * kSquare) * kTexel, origin + (kBoardY0 + j * kSquare) * kTexel, 0.0);
  return p;
}

render::GlRendererOptions chessboardOptions() {
  render::GlRendererOptions o;
  o.ground_texture_origin_m = Eigen::Vector2d::Constant(-0.5 * kTexels * kTexel);
  o.ground_texture_size_m = Eigen::Vector2d::Constant(kTexels * kTexel);
  return o;
}

cv::Mat greyImage(const render::RenderedImage& img) {
  cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.rgb.data()));
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  return grey;
}

struct Agreement {
  double worst = 0.0;                 // largest distance [px]
  Eigen::Vector2d mean{0.0, 0.0};     // mean offset found - projected [px]: a convention error would show here
};

// Chessboard corners OpenCV finds in the rendered image against slam::project of the true
// corners (each found corner matched to the nearest projection).
Agreement chessboardAgreement(const slam::Pinhole& cam, const slam::SE3& T_wc) {
  render::GlRenderer r(cam, {}, chessboardOptions());
  r.setTexture(render::kGroundSurface, chessboardTexture());
  render::Scene sc;
  sc.camera = cam;
  sc.T_wc = T_wc;
  const render::RenderedImage img = r.render(sc, {true, false, false});
  const cv::Mat grey = greyImage(img);
  std::vector<cv::Point2f> found;
  const bool ok = cv::findChessboardCorners(grey, cv::Size(kSquaresX - 1, kSquaresY - 1), found,
                                            cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  REQUIRE(ok);
  cv::cornerSubPix(grey, found, cv::Size(6, 6), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  const std::vector<Eigen::Vector3d> truth = chessboardCorners();
  REQUIRE(found.size() == truth.size());
  Agreement a;
  for (const cv::Point2f& f : found) {
    Eigen::Vector2d best = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    for (const Eigen::Vector3d& p : truth) {
      const Eigen::Vector2d d = Eigen::Vector2d(f.x, f.y) - slam::projectWorld(cam, T_wc, p);
      if (d.norm() < best.norm()) best = d;
    }
    a.worst = std::max(a.worst, best.norm());
    a.mean += best / static_cast<double>(found.size());
  }
  return a;
}

}  // namespace

TEST_CASE("glProjection puts a camera point at window (u + 0.5, height - v - 0.5)", "[render][unit]") {
  const slam::Pinhole cam = oddCamera();
  const double n = 0.05, f = 100.0;
  const Eigen::Matrix4d P = render::glProjection(cam, n, f);
  for (const Eigen::Vector3d& p_c : {Eigen::Vector3d(0.3, -0.2, 1.7), Eigen::Vector3d(-4.0, 2.5, 9.0),
                                     Eigen::Vector3d(0.0, 0.0, n), Eigen::Vector3d(1.0, 1.0, f)}) {
    const Eigen::Vector4d clip = P * p_c.homogeneous();
    const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
    const Eigen::Vector2d window(0.5 * (ndc.x() + 1.0) * cam.width, 0.5 * (ndc.y() + 1.0) * cam.height);
    const Eigen::Vector2d uv = slam::project(cam, p_c);
    CHECK(window.x() == Approx(uv.x() + 0.5).margin(1e-9));
    CHECK(window.y() == Approx(cam.height - uv.y() - 0.5).margin(1e-9));
    const double d = 0.5 * (ndc.z() + 1.0);
    CHECK(render::depthFromWindow(d, n, f) == Approx(p_c.z()).epsilon(1e-12));
  }
  CHECK(render::depthFromWindow(0.0, n, f) == Approx(n));
  CHECK(render::depthFromWindow(1.0, n, f) == Approx(f));
}

// 63 inner corners per view, located by cv::findChessboardCorners and cv::cornerSubPix
// (13 x 13 window). Measured on llvmpipe (Mesa 22.3.6): largest error 0.035 px (oblique,
// odd camera), 0.041 px (oblique, rolled), 0.041 px (odd camera looking straight down);
// mean offset below 0.005 px in each, where a half-pixel convention error would give 0.5 px.
// With one-texel steps instead of ramped edges the corner finder alone errs up to 0.1 px.
TEST_CASE("a rendered chessboard's corners land on slam::project to 0.1 px", "[render][unit]") {
  slam::Pinhole cam = oddCamera();
  slam::SE3 T_wc;
  SECTION("off-centre, non-square intrinsics, oblique view") {
    T_wc = lookAt({0.15, -0.75, 0.85}, {0.02, 0.03, 0.0});
  }
  SECTION("centred camera, rolled oblique view") {
    cam = slam::Pinhole{};
    T_wc = lookAt({-0.5, -0.4, 0.9}, {0.0, 0.0, 0.0});
    T_wc.R = T_wc.R * slam::rotZ(0.35);  // roll about the optical axis
  }
  SECTION("odd camera looking straight down") {
    T_wc = lookAt({0.0, -0.001, 1.0}, {0.0, 0.0, 0.0});
  }
  const Agreement a = chessboardAgreement(cam, T_wc);
  INFO("max corner error " << a.worst << " px, mean offset " << a.mean.transpose() << " px");
  CHECK(a.worst < 0.1);
  CHECK(a.mean.norm() < 0.02);
}

namespace {

render::Solid box(const Eigen::Vector2d& p, double yaw, const Eigen::Vector3d& size, int object) {
  render::Solid s;
  s.shape = render::Solid::Shape::Box;
  s.T_ws.R = slam::rotZ(yaw);
  s.T_ws.t = Eigen::Vector3d(p.x(), p.y(), 0.0);
  s.size = size;
  s.object = object;
  return s;
}

render::Solid cylinder(const Eigen::Vector2d& p, double radius, double height, int object) {
  render::Solid s = box(p, 0.0, Eigen::Vector3d(radius, radius, height), object);
  s.shape = render::Solid::Shape::Cylinder;
  return s;
}

// A corner of a room: two walls, a table, and two moving objects (a box and a cylinder),
// seen by a camera at eye height looking north-east.
struct RoomCorner {
  std::vector<render::Solid> statics{box({2.0, 4.0}, 0.0, {8.0, 0.2, 2.5}, -1),       // north wall, face y = 3.9
                                     box({5.0, 1.0}, M_PI / 2, {6.0, 0.2, 2.5}, -1),  // east wall, face x = 4.9
                                     box({3.0, 2.5}, 0.3, {1.0, 0.6, 0.75}, -1)};     // table
  render::Scene scene;
  RoomCorner() {
    scene.camera = oddCamera();
    scene.T_wc = lookAt({-1.5, -2.5, 1.5}, {3.0, 2.5, 0.8});
    scene.solids = statics;
    scene.solids.push_back(box({0.6, -1.6}, 0.4, {0.5, 0.3, 1.7}, 0));
    scene.solids.push_back(cylinder({2.6, 0.4}, 0.25, 1.7, 1));
  }
};

// Where the ray through pixel uv meets the plane n . p = c (world), and its camera depth.
Eigen::Vector3d rayPlane(const render::Scene& sc, const Eigen::Vector2d& uv, const Eigen::Vector3d& n, double c,
                         double* depth) {
  const Eigen::Vector3d d_w = sc.T_wc.R * slam::backProject(sc.camera, uv);  // z_c = 1 along it
  const double t = (c - n.dot(sc.T_wc.t)) / n.dot(d_w);
  *depth = t;
  return sc.T_wc.t + t * d_w;
}

}  // namespace

// One step of a 24-bit depth buffer at depth z [m]: dz = z^2 (f - n) / (n f) 2^-24, for the
// default near 0.05 m and far 100 m: 3.0e-5 m at 5 m, 1.2e-3 m at 32 m.
double depthStep(double z) { return z * z * (100.0 - 0.05) / (0.05 * 100.0) * std::ldexp(1.0, -24); }

// Measured: 1.9e-6 m at 2 m square to the axis (0.4 steps); over the oblique ground out to
// 40 m at most 2.0 steps (the rasteriser interpolates depth in float).
TEST_CASE("the depth buffer gives the metric depth along the optical axis", "[render][unit]") {
  render::GlRenderer r(oddCamera(), {});
  render::Scene sc;
  sc.camera = oddCamera();
  SECTION("plane square to the axis: the same depth everywhere") {
    sc.T_wc.R = lookAt({0, 0, 0}, {0, 1e-9, -1}).R;
    sc.T_wc.t = Eigen::Vector3d(0.3, -0.2, 2.0);
    const render::RenderedImage img = r.render(sc);
    double worst = 0.0;
    for (float z : img.depth_m) worst = std::max(worst, std::abs(z - 2.0));
    INFO("largest depth error " << worst << " m, " << worst / depthStep(2.0) << " steps");
    CHECK(worst < 3.0 * depthStep(2.0));
  }
  SECTION("oblique ground: depth at every pixel centre against the ray-plane intersection") {
    sc.T_wc = lookAt({-1.0, -2.0, 1.5}, {1.0, 3.0, 0.0});
    const render::RenderedImage img = r.render(sc);
    double worst_steps = 0.0, worst_m = 0.0;
    int ground = 0, sky = 0;
    for (int v = 0; v < img.height; ++v)
      for (int u = 0; u < img.width; ++u) {
        double z = 0.0;
        rayPlane(sc, Eigen::Vector2d(u, v), Eigen::Vector3d::UnitZ(), 0.0, &z);
        if (!(z > 0.0 && z < 40.0) || img.id[img.index(u, v)] != render::kGroundSurface) continue;
        ++ground;
        const double err = std::abs(img.depth_m[img.index(u, v)] - z);
        worst_steps = std::max(worst_steps, err / depthStep(z));
        worst_m = std::max(worst_m, err);
      }
    for (std::size_t k = 0; k < img.id.size(); ++k)
      if (img.id[k] == render::kBackgroundSurface) {
        ++sky;
        CHECK(std::isinf(img.depth_m[k]));
      }
    INFO("largest depth error " << worst_steps << " steps (" << worst_m << " m) over " << ground << " ground pixels");
    CHECK(ground > 100000);
    CHECK(sky > 1000);
    CHECK(worst_steps < 4.0);
  }
}

TEST_CASE("the id pass tells ground, walls, obstacles and moving objects apart", "[render][unit]") {
  RoomCorner room;
  render::GlRenderer r(room.scene.camera, room.statics);
  const render::RenderedImage img = r.render(room.scene);
  // Points on faces turned to the camera, away from their edges, each with the surface that
  // must be seen there (nothing stands between the camera and them in this scene).
  struct Probe {
    Eigen::Vector3d p_w;
    std::uint16_t id;
  };
  std::vector<Probe> probes;
  const render::Solid& walker = room.scene.solids[3];
  for (double s : {-0.15, 0.0, 0.15})
    for (double z : {0.9, 1.2, 1.5})  // the walker's -y face (y = -0.15 in its frame)
      probes.push_back({walker.T_ws.R * Eigen::Vector3d(s, -0.15, z) + walker.T_ws.t, render::objectSurface(0)});
  for (double a : {-3.0, -2.5, -2.0})  // the cylinder's side facing the camera
    for (double z : {0.3, 1.0})
      probes.push_back({Eigen::Vector3d(2.6 + 0.25 * std::cos(a), 0.4 + 0.25 * std::sin(a), z), render::objectSurface(1)});
  for (double x : {0.5, 2.0})
    probes.push_back({Eigen::Vector3d(x, 3.9, 2.0), render::staticSurface(0)});
  probes.push_back({Eigen::Vector3d(4.9, 2.0, 2.0), render::staticSurface(1)});
  probes.push_back({room.statics[2].T_ws.t + Eigen::Vector3d(0.0, 0.0, 0.75), render::staticSurface(2)});
  probes.push_back({Eigen::Vector3d(0.5, -0.2, 0.0), render::kGroundSurface});
  for (const Probe& pr : probes) {
    const Eigen::Vector2d uv = slam::projectWorld(room.scene.camera, room.scene.T_wc, pr.p_w);
    INFO("probe " << pr.p_w.transpose() << " projects to " << uv.transpose());
    REQUIRE(slam::inImage(room.scene.camera, uv, 3.0));
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const int u = static_cast<int>(std::lround(uv.x())) + du, v = static_cast<int>(std::lround(uv.y())) + dv;
        INFO("probe " << pr.p_w.transpose() << " at pixel " << u << ", " << v);
        CHECK(img.id[img.index(u, v)] == pr.id);
      }
  }
  // Only these ids, and every one of them, appear; the top rows see over the walls.
  std::map<std::uint16_t, int> count;
  for (std::uint16_t id : img.id) ++count[id];
  CHECK(count.size() == 7);
  for (std::uint16_t id : {render::kBackgroundSurface, render::kGroundSurface, render::staticSurface(0),
                           render::staticSurface(1), render::staticSurface(2), render::objectSurface(0),
                           render::objectSurface(1)})
    CHECK(count[id] > 100);
  CHECK(render::surfaceObject(render::objectSurface(1)) == 1);
  CHECK(render::surfaceObject(render::staticSurface(1)) == -1);
}

TEST_CASE("the same scene gives the same bytes, whatever was rendered before", "[render][unit]") {
  RoomCorner room;
  render::GlRenderer r(room.scene.camera, room.statics);
  const render::RenderedImage a = r.render(room.scene);
  render::Scene other = room.scene;
  other.T_wc = lookAt({1.0, 0.0, 1.0}, {-3.0, -2.0, 0.5});
  other.solids[3].T_ws.t.x() += 0.3;
  const render::RenderedImage b_other = r.render(other);
  const render::RenderedImage b = r.render(room.scene);
  render::GlRenderer r2(room.scene.camera, room.statics);  // a second context, textures built anew
  const render::RenderedImage c = r2.render(room.scene);
  CHECK(a.rgb != b_other.rgb);
  CHECK(a.rgb == b.rgb);
  CHECK(a.id == b.id);
  CHECK(std::memcmp(a.depth_m.data(), b.depth_m.data(), a.depth_m.size() * sizeof(float)) == 0);
  CHECK(a.rgb == c.rgb);
  CHECK(a.id == c.id);
  CHECK(std::memcmp(a.depth_m.data(), c.depth_m.data(), a.depth_m.size() * sizeof(float)) == 0);
  // A different texture seed changes the colours, not the geometry.
  render::GlRendererOptions o;
  o.texture_seed = 99;
  render::GlRenderer r3(room.scene.camera, room.statics, o);
  const render::RenderedImage d = r3.render(room.scene);
  CHECK(a.rgb != d.rgb);
  CHECK(a.id == d.id);
}

// Tolerance: on a planar face the inverse-depth interpolation is exact up to the depth
// buffer (a step is 3e-5 m at 5 m, 7.6e-5 m at 8 m); measured here: 3.6e-5 of the depth
// inside faces; at a surface boundary (the nearest pixel's depth) 5.1e-3.
TEST_CASE("pixelTruth gives the world point and surface at a sub-pixel position", "[render][unit]") {
  RoomCorner room;
  const render::Scene& sc = room.scene;
  render::GlRenderer r(sc.camera, room.statics);
  const render::RenderedImage img = r.render(sc);
  slam::Rng rng(42);
  int ground = 0, wall = 0, boundary = 0;
  double worst = 0.0, worst_boundary = 0.0;
  for (int n = 0; n < 4000; ++n) {
    const Eigen::Vector2d uv(rng.uniform(-0.5, sc.camera.width - 0.5), rng.uniform(-0.5, sc.camera.height - 0.5));
    Eigen::Vector3d p_w;
    int id = -1;
    if (!render::pixelTruth(img, sc.camera, sc.T_wc, uv, &p_w, &id)) {
      CHECK(img.id[img.index(static_cast<int>(std::floor(uv.x() + 0.5)), static_cast<int>(std::floor(uv.y() + 0.5)))] ==
            render::kBackgroundSurface);
      continue;
    }
    double z = 0.0;
    Eigen::Vector3d truth;
    if (id == render::kGroundSurface) {
      truth = rayPlane(sc, uv, Eigen::Vector3d::UnitZ(), 0.0, &z);
      ++ground;
    } else if (id == render::staticSurface(0) && p_w.z() < 2.45) {  // the north wall's face y = 3.9
      truth = rayPlane(sc, uv, Eigen::Vector3d::UnitY(), 3.9, &z);
      ++wall;
    } else {
      continue;
    }
    // Inside a face the four pixel centres around uv show the same surface; at a boundary
    // pixelTruth falls back on the nearest pixel's depth.
    const int i0 = static_cast<int>(std::floor(uv.x())), j0 = static_cast<int>(std::floor(uv.y()));
    bool inside = i0 >= 0 && j0 >= 0 && i0 + 1 < img.width && j0 + 1 < img.height;
    for (int k = 0; k < 4 && inside; ++k) inside = img.id[img.index(i0 + k % 2, j0 + k / 2)] == id;
    const double err = (p_w - truth).norm() / z;
    if (inside) {
      worst = std::max(worst, err);
    } else {
      ++boundary;
      worst_boundary = std::max(worst_boundary, err);
    }
  }
  INFO("largest error " << worst << " of the depth inside faces, " << worst_boundary << " at " << boundary
                        << " boundary points, over " << ground << " ground and " << wall << " wall points");
  CHECK(ground > 1000);
  CHECK(wall > 300);
  CHECK(worst < 1e-4);
  CHECK(worst_boundary < 2e-2);
  Eigen::Vector3d p;
  int id = 7;
  CHECK_FALSE(render::pixelTruth(img, sc.camera, sc.T_wc, Eigen::Vector2d(-0.6, 10.0), &p, &id));
  CHECK(id == 7);
}

TEST_CASE("each pass alone gives the same buffer as all passes together", "[render][unit]") {
  RoomCorner room;
  render::GlRenderer r(room.scene.camera, room.statics);
  const render::RenderedImage all = r.render(room.scene);
  const render::RenderedImage colour = r.render(room.scene, {true, false, false});
  const render::RenderedImage depth = r.render(room.scene, {false, true, false});
  const render::RenderedImage id = r.render(room.scene, {false, false, true});
  CHECK(colour.rgb == all.rgb);
  CHECK(colour.depth_m.empty());
  CHECK(colour.id.empty());
  REQUIRE(depth.depth_m.size() == all.depth_m.size());
  CHECK(std::memcmp(depth.depth_m.data(), all.depth_m.data(), all.depth_m.size() * sizeof(float)) == 0);
  CHECK(depth.rgb.empty());
  CHECK(id.id == all.id);
  render::Scene wrong = room.scene;
  wrong.camera.width = 320;
  CHECK_THROWS_AS(r.render(wrong), std::invalid_argument);
}

// The two sensors agree: every point the projection sensor measures in a room_walkers frame
// is, at its noise-free pixel, on the rendered surface it belongs to. Measured at frames 150
// and 450: 69 and 45 points, all on their own object; median position error 5e-6 and 1e-5
// of the depth; one point (frame 450) off by 0.3 of its depth: it lies on a silhouette and
// the nearest pixel shows the wall behind it.
TEST_CASE("pixelTruth at the projection sensor's pixels finds the scene's points", "[render][scenario]") {
  sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml");
  REQUIRE(lr.ok());
  const sim::Scenario& s = *lr.scenario;
  sim::Simulation run(s, 0);
  render::GlRendererOptions o;
  o.texture_seed = s.seed;
  render::GlRenderer r(s.camera.intrinsics, run.world().staticSolids(), o);
  for (int frame : {150, 450}) {
    while (run.nextIndex() < frame) run.step();
    const sim::SimFrame& f = run.step();
    const render::Scene sc = run.world().scene(s.camera.intrinsics, f.camera.T_wc);
    const render::RenderedImage img = r.render(sc);
    std::map<int, Eigen::Vector3d> p_true;
    for (const render::ScenePoint& p : sc.points) p_true[p.id] = p.p_w;
    int checked = 0, wrong_object = 0, far = 0;
    std::vector<double> rel;
    for (const render::MeasurementTruth& m : f.truth.measurements) {
      if (m.outlier) continue;
      Eigen::Vector3d p_w;
      int id = -1;
      REQUIRE(render::pixelTruth(img, sc.camera, sc.T_wc, m.uv_true, &p_w, &id));
      ++checked;
      wrong_object += render::surfaceObject(static_cast<std::uint16_t>(id)) != m.object;
      const double e = (p_w - p_true.at(m.id)).norm() / m.depth;
      rel.push_back(e);
      far += e > 1e-3;
    }
    std::sort(rel.begin(), rel.end());
    INFO("frame " << frame << ": " << checked << " points, " << wrong_object << " with another object, " << far
                  << " off by more than 1e-3 of the depth, median " << rel[rel.size() / 2] << ", largest " << rel.back());
    CHECK(checked > 30);
    CHECK(wrong_object <= checked / 20);
    CHECK(far <= checked / 20);
    CHECK(rel[rel.size() / 2] < 1e-4);
  }
}
