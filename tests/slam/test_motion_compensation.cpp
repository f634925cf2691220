// Camera-motion compensation: the rotation and plane homographies against the projections of
// points at infinity and on the plane, and the warped background model on a textured scene
// that the camera pans across (foreground only where the view uncovers new pixels).
#include <catch2/catch.hpp>

#include "slam/detection/background_gmm.hpp"
#include "slam/detection/motion_compensation.hpp"
#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/util/rng.hpp"

using namespace slam::detection;

namespace {
Eigen::Vector2d dehom(const Eigen::Vector3d& x) { return x.head<2>() / x(2); }
}  // namespace

TEST_CASE("rotation and plane homographies carry pixels as the projections do", "[unit][detection]") {
  slam::Pinhole cam;
  const Eigen::Matrix3d K = cam.K();
  slam::Rng rng(11);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Vector3d w(rng.normal(0.0, 0.1), rng.normal(0.0, 0.1), rng.normal(0.0, 0.1));
    const Eigen::Matrix3d R = slam::so3Exp(w);
    const Eigen::Vector3d t(rng.normal(0.0, 0.5), rng.normal(0.0, 0.2), rng.normal(0.0, 0.5));
    // The ground 1.5 m below a camera looking slightly down: n in camera-0 coordinates (y down).
    const Eigen::Vector3d n = slam::so3Exp(Eigen::Vector3d(rng.normal(0.0, 0.2), 0.0, 0.0)) * Eigen::Vector3d(0, 1, 0);
    const double d = 1.5;
    const Eigen::Matrix3d Hp = planeHomography(K, R, t, n, d), Hr = rotationHomography(K, R);
    for (int k = 0; k < 10; ++k) {
      // A point of the plane in front of camera 0: a ray through a pixel of the lower half, cut with the plane.
      const Eigen::Vector3d ray = K.inverse() * Eigen::Vector3d(rng.uniform(0, 639), rng.uniform(300, 479), 1.0);
      if (n.dot(ray) <= 0.05) continue;
      const Eigen::Vector3d p0 = ray * (d / n.dot(ray));
      const Eigen::Vector3d p1 = R * p0 + t;
      if (p1.z() <= 0.1) continue;
      const Eigen::Vector2d u0 = slam::project(cam, p0), u1 = slam::project(cam, p1);
      CHECK((dehom(Hp * Eigen::Vector3d(u0.x(), u0.y(), 1.0)) - u1).norm() < 1e-9);
      // A point at infinity along the same ray: only the rotation matters.
      const Eigen::Vector2d v1 = slam::project(cam, R * (ray * 1e12) + t);
      CHECK((dehom(Hr * Eigen::Vector3d(u0.x(), u0.y(), 1.0)) - v1).norm() < 1e-6);
    }
  }
}

TEST_CASE("warped background model: a panning camera sees no foreground but the uncovered strip", "[unit][detection]") {
  // A 200 x 120 view of a wide random texture; each frame the camera pans by 3 px (a pure
  // image translation, the homography of a small rotation about the y axis to first order).
  const int W = 200, H = 120, shift = 3, frames = 40;
  slam::Rng rng(21);
  std::vector<std::uint8_t> world(static_cast<std::size_t>(W + shift * frames) * H);
  for (auto& v : world) v = static_cast<std::uint8_t>(rng.uniformInt(256));
  auto view = [&](int f) {
    ImageU8 img(W, H, 1);
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) img.data[r * W + c] = world[static_cast<std::size_t>(r) * (W + shift * frames) + c + shift * f];
    return img;
  };
  Eigen::Matrix3d T = Eigen::Matrix3d::Identity();
  T(0, 2) = -shift;  // x_new = x_old - shift
  BackgroundGmm compensated, plain;
  long fg_comp = 0, fg_plain = 0, uncovered = 0;
  for (int f = 0; f < frames; ++f) {
    if (f > 0) uncovered = compensated.warp(T);
    const LabelImage a = compensated.apply(view(f)), b = plain.apply(view(f));
    if (f < 20) continue;  // scored once both have learnt
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        const bool in_strip = c >= W - shift;
        if (!in_strip) fg_comp += a.labels[r * W + c];
        fg_plain += b.labels[r * W + c];
      }
  }
  CHECK(uncovered == shift * H);
  CHECK(fg_comp == 0);
  // Without compensation a fifth of the pixels are foreground (measured 101223 of 480000 pixel
  // frames): the mixtures soak up part of the texture, the rest is "moving".
  CHECK(fg_plain > 0.15 * 20 * W * H);
}

TEST_CASE("warpImage and warpLabels: translations, a half-pixel shift, the border", "[unit][detection]") {
  ImageU8 img(6, 4, 1);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 6; ++c) img.data[r * 6 + c] = static_cast<std::uint8_t>(10 * c + r);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  H(0, 2) = 2.0;  // dst(x) = src(x + 2)
  const ImageU8 w = warpImage(img, H);
  CHECK(w.data[1 * 6 + 0] == img.data[1 * 6 + 2]);
  CHECK(w.data[1 * 6 + 3] == img.data[1 * 6 + 5]);
  CHECK(w.data[1 * 6 + 5] == img.data[1 * 6 + 5]);  // beyond the source: its border repeated
  H(0, 2) = 0.5;                                     // between two columns: their mean (10 c + r + 5)
  CHECK(warpImage(img, H).data[2 * 6 + 1] == 10 * 1 + 2 + 5);
  LabelImage l(6, 4);
  l.labels[1 * 6 + 4] = 1;
  H(0, 2) = 2.0;
  const LabelImage lw = warpLabels(l, H);
  CHECK(lw.labels[1 * 6 + 2] == 1);
  CHECK(lw.labels[1 * 6 + 4] == 0);
  CHECK(lw.labels[1 * 6 + 5] == 0);  // its source is outside: 0
}
