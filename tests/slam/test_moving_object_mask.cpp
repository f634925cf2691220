// The moving-object mask of a moving camera (slam/detection/moving_object_mask): a camera
// translating and turning over a textured ground, drawn exactly (each pixel's ray meets the
// floor z = 0), with a patch of another texture sliding over the floor. Registered by the
// ground-plane homography the static floor gives (almost) no foreground and the patch is found;
// by rotation alone or not at all the floor's parallax is foreground. Also the dilation.
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "slam/detection/moving_object_mask.hpp"

using namespace slam::detection;

namespace {

constexpr int kW = 160, kH = 120;

Eigen::Matrix3d intrinsics() {
  Eigen::Matrix3d K;
  K << 120, 0, 79.5, 0, 120, 59.5, 0, 0, 1;
  return K;
}

// Camera looking along +x, `pitch` below the horizon, turned by `yaw` about z.
Eigen::Matrix3d cameraRotation(double pitch, double yaw) {
  const Eigen::Vector3d x_c(0, -1, 0), z_c(std::cos(pitch), 0, -std::sin(pitch));
  Eigen::Matrix3d R;
  R.col(0) = x_c;
  R.col(1) = z_c.cross(x_c);
  R.col(2) = z_c;
  return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * R;
}

double floorTexture(double x, double y) { return 128 + 50 * std::sin(4.0 * x) * std::cos(3.0 * y) + 30 * std::sin(9.0 * x + 5.0 * y); }
double patchTexture(double x, double y) { return 128 + 90 * std::cos(11.0 * x - 7.0 * y); }

// The floor seen from (R_wc, t_wc), with a 0.4 m square patch centred at `patch` (its texture
// moves with it), and the truth mask of the patch.
ImageU8 render(const Eigen::Matrix3d& R_wc, const Eigen::Vector3d& t_wc, const Eigen::Vector2d& patch, LabelImage* truth,
               std::vector<float>* depth = nullptr) {
  const Eigen::Matrix3d Kinv = intrinsics().inverse();
  ImageU8 img(kW, kH, 1);
  *truth = LabelImage(kW, kH);
  if (depth) depth->assign(static_cast<std::size_t>(kW) * kH, 0.0f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      const Eigen::Vector3d d = R_wc * (Kinv * Eigen::Vector3d(u, v, 1));
      REQUIRE(d.z() < 0);
      const Eigen::Vector3d p = t_wc - t_wc.z() / d.z() * d;
      const Eigen::Vector2d q = p.head<2>() - patch;
      const bool on = std::abs(q.x()) < 0.2 && std::abs(q.y()) < 0.2;
      const double g = on ? patchTexture(q.x(), q.y()) : floorTexture(p.x(), p.y());
      img.data[static_cast<std::size_t>(v) * kW + u] = static_cast<std::uint8_t>(std::lround(std::clamp(g, 0.0, 255.0)));
      truth->labels[static_cast<std::size_t>(v) * kW + u] = on;
      if (depth) (*depth)[static_cast<std::size_t>(v) * kW + u] = static_cast<float>((R_wc.transpose() * (p - t_wc)).z());
    }
  return img;
}

struct Score {
  long tp = 0, fp = 0, fn = 0;
  int references = 0;
  double registration = 0;  // mean RMS over the frames with one
  int registered = 0;
  double f() const { return 2.0 * tp / (2.0 * tp + fp + fn); }
};

// 60 frames: the camera 1.5 m up moves 1 cm a frame along x and turns 0.2 deg a frame; the patch
// slides at 2 cm a frame across the view from frame 30 on (before it, it sits outside the view).
Score run(Compensation c, int frames = 60) {
  MovingObjectMaskOptions o;
  o.compensation = c;
  o.dilate_px = 0;
  o.min_area_px = 0;  // the sliding patch's foreground is its edges, in parts below the default 150 px
  o.labelling = Labelling::kGmm;
  MovingObjectMask mask(intrinsics(), o);
  Score s;
  for (int k = 0; k < frames; ++k) {
    const Eigen::Matrix3d R = cameraRotation(0.9, 0.0035 * k);
    const Eigen::Vector3d t(0.01 * k, 0.0, 1.5);
    const Eigen::Vector2d patch = k < 30 ? Eigen::Vector2d(-20, 0) : Eigen::Vector2d(1.8 + 0.01 * k, -0.6 + 0.02 * (k - 30));
    LabelImage truth;
    std::vector<float> depth;
    const ImageU8 img = render(R, t, patch, &truth, &depth);
    const LabelImage& m = mask.process(img, R, t, &depth);
    s.references += mask.report().new_reference ? 1 : 0;
    if (std::isfinite(mask.report().registration_rms)) {
      s.registration += mask.report().registration_rms;
      ++s.registered;
    }
    if (k < 35) continue;
    for (std::size_t p = 0; p < truth.pixels(); ++p) {
      s.tp += m.labels[p] && truth.labels[p];
      s.fp += m.labels[p] && !truth.labels[p];
      s.fn += !m.labels[p] && truth.labels[p];
    }
  }
  s.registration /= std::max(1, s.registered);
  return s;
}

}  // namespace

TEST_CASE("moving-object mask: the ground homography registers a translating camera", "[unit][detection]") {
  const Score ground = run(Compensation::kGround);
  const Score rotation = run(Compensation::kRotation);
  const Score none = run(Compensation::kNone);
  const Score depth = run(Compensation::kDepth);  // the floor's exact depth: the same map as the ground's
  INFO("depth F " << depth.f() << " fp " << depth.fp << " reg " << depth.registration);
  INFO("ground F " << ground.f() << " fp " << ground.fp << " refs " << ground.references << " reg " << ground.registration);
  INFO("rotation F " << rotation.f() << " fp " << rotation.fp << " refs " << rotation.references << " reg " << rotation.registration);
  INFO("none F " << none.f() << " fp " << none.fp << " reg " << none.registration);
  CHECK(ground.tp + ground.fn > 5000);  // the patch is in view over the scored frames
  // The camera moves 0.59 m and turns 6.9 deg: new references by distance (0.15 m) at least 3 times.
  CHECK(ground.references >= 4);
  CHECK(none.references == 1);
  // Measured: ground F 0.452 (695 false pixels), depth the same, rotation 0.128 (25,072), none
  // 0.115 (21,658); registration RMS 2.47, 15.3 and 38.4 grey levels.
  CHECK(ground.f() > 0.35);
  CHECK(ground.f() > rotation.f() + 0.2);
  CHECK(ground.f() > none.f() + 0.2);
  // Registration error: bilinear resampling of the exact floor against its parallax.
  CHECK(ground.registration < 3.0);
  CHECK(rotation.registration > 2 * ground.registration);
  CHECK(none.registration > 2 * ground.registration);
  CHECK(std::abs(depth.f() - ground.f()) < 0.05);
  CHECK(depth.registration < 3.0);
}

TEST_CASE("moving-object mask: a still camera needs no new reference and the graph cut agrees with ICM", "[unit][detection]") {
  MovingObjectMaskOptions o;
  o.dilate_px = 0;
  o.min_area_px = 0;
  const Eigen::Matrix3d R = cameraRotation(0.9, 0.0);
  const Eigen::Vector3d t(0, 0, 1.5);
  o.labelling = Labelling::kIcm;
  MovingObjectMask icm(intrinsics(), o);
  o.labelling = Labelling::kGraphCut;
  MovingObjectMask cut(intrinsics(), o);
  int refs = 0;
  long differ = 0, fg = 0;
  double reg_max = 0;
  for (int k = 0; k < 40; ++k) {
    LabelImage truth;
    const ImageU8 img = render(R, t, Eigen::Vector2d(2.0, -0.8 + 0.03 * k), &truth);
    icm.process(img, R, t);
    cut.process(img, R, t);
    refs += icm.report().new_reference ? 1 : 0;
    if (k == 0) CHECK(std::isnan(icm.report().registration_rms));  // the reference frame itself
    else reg_max = std::max(reg_max, icm.report().registration_rms);  // identity warp: only the patch's missed pixels
    for (std::size_t p = 0; p < truth.pixels(); ++p) {
      differ += icm.labels().labels[p] != cut.labels().labels[p];
      fg += icm.labels().labels[p];
    }
  }
  INFO("fg " << fg << " differ " << differ << " registration max " << reg_max);
  CHECK(refs == 1);
  // Measured: 2263 foreground pixels, 29 differ; the largest registration RMS 9.9 grey levels,
  // from the patch's pixels the mask misses (the warp is the identity).
  CHECK(reg_max < 12.0);
  CHECK(fg > 1000);
  CHECK(differ < fg / 50);
  // Depth compensation without a depth map of the image's size is a caller's error.
  o.compensation = Compensation::kDepth;
  MovingObjectMask by_depth(intrinsics(), o);
  LabelImage truth;
  const ImageU8 img = render(R, t, Eigen::Vector2d(2.0, 0.0), &truth);
  CHECK_THROWS_AS(by_depth.process(img, R, t), std::invalid_argument);
  const std::vector<float> short_depth(10, 1.0f);
  CHECK_THROWS_AS(by_depth.process(img, R, t, &short_depth), std::invalid_argument);
}

TEST_CASE("dilateSquare is the max over a (2r+1)-square", "[unit][detection]") {
  LabelImage in(9, 7);
  in.labels[3 * 9 + 4] = 1;  // (4, 3)
  in.labels[0] = 1;          // (0, 0)
  const LabelImage out = dilateSquare(in, 2);
  for (int v = 0; v < 7; ++v)
    for (int u = 0; u < 9; ++u) {
      const bool expect = (std::abs(u - 4) <= 2 && std::abs(v - 3) <= 2) || (u <= 2 && v <= 2);
      INFO("u " << u << " v " << v);
      CHECK((out.labels[static_cast<std::size_t>(v) * 9 + u] != 0) == expect);
    }
  CHECK(dilateSquare(in, 0).labels == in.labels);
}
