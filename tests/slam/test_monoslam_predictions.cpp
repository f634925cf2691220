// MonoSlam::predictMeasurements (the active-search regions of the image mode) against a
// dense H P H^T + R assembled from the state's blocks, and its innovation statistic on a
// consistent run: the mean of (z - h)^T S^-1 (z - h) over the measured features near 2.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <vector>

#include "slam/landmarks/landmark_model.hpp"
#include "slam/monoslam/monoslam.hpp"
#include "slam/util/rng.hpp"

using namespace slam;

namespace {

// A camera moving along x past a wall of points at y = 4 (1 px noise, ids 0..n-1).
struct WallRun {
  Pinhole cam;
  std::vector<Eigen::Vector3d> points;
  SE3 pose(double t) const {
    SE3 T;
    // Camera looking along +y (x right, y down -> world -z, z forward -> world +y).
    T.R << 1, 0, 0, 0, 0, 1, 0, -1, 0;
    T.t = Eigen::Vector3d(0.4 * t, 0.0, 1.5);
    return T;
  }
  Frame measure(int k, double t, Rng& rng) const {
    Frame f;
    f.index = k;
    f.t = t;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d p_c = pose(t).R.transpose() * (points[i] - pose(t).t);
      if (p_c.z() <= 0.1) continue;
      const Eigen::Vector2d uv = projectWorld(cam, pose(t), points[i]) + Eigen::Vector2d(rng.normal(), rng.normal());
      if (!inImage(cam, uv, 2.0)) continue;
      // Points 0-5 are the known ones (ids 1000 + i).
      f.features.push_back({i < 6 ? 1000 + static_cast<int>(i) : static_cast<int>(i), uv, 1.0});
    }
    std::sort(f.features.begin(), f.features.end(),
              [](const FeatureMeasurement& a, const FeatureMeasurement& b) { return a.id < b.id; });
    return f;
  }
};

WallRun makeWall(Rng& rng) {
  WallRun w;
  for (int i = 0; i < 150; ++i)
    w.points.emplace_back(-3.0 + 8.0 * rng.uniform(), 4.0 + 2.0 * rng.uniform(), 3.0 * rng.uniform());
  return w;
}

MonoSlam makeFilter(const WallRun& w) {
  MonoSlamOptions o;
  o.max_new_per_frame = 5;
  o.process.sigma_linear_acc = 0.05;
  o.process.sigma_angular_acc = 0.05;
  MonoSlam::InitialCamera ic;
  ic.T_wc = w.pose(0.0);
  ic.v_w = Eigen::Vector3d(0.4, 0, 0);
  ic.sigma_velocity = 0.01;
  ic.sigma_angular_velocity = 0.01;
  MonoSlam f(w.cam, o, ic);
  // A few known points fix the frame and scale.
  for (int i = 0; i < 6; ++i) f.addKnownLandmark(1000 + i, w.points[static_cast<std::size_t>(i)], 1e-6 * Eigen::Matrix3d::Identity());
  return f;
}

}  // namespace

TEST_CASE("predictMeasurements equals the dense H P H^T + R of each visible map feature", "[monoslam][unit]") {
  Rng rng(31);
  const WallRun w = makeWall(rng);
  MonoSlam f = makeFilter(w);
  for (int k = 0; k < 15; ++k) {
    const double t = k / 30.0;
    f.predict(t);
    f.update(w.measure(k, t, rng));
  }
  f.predict(15 / 30.0);
  const double sigma = 0.7;
  const std::vector<MeasurementPrediction> pred = f.predictMeasurements(sigma);
  REQUIRE(pred.size() >= 15);  // 6 known points and new features while few match
  for (std::size_t i = 1; i < pred.size(); ++i) CHECK(pred[i - 1].id < pred[i].id);

  // Dense: H has the model's Jacobians at the camera's (r, q) columns and the block's.
  const EkfState& s = f.state();
  const int n = s.dim();
  const auto xc = s.segment(s.blocks().front().id);
  REQUIRE(s.blocks().front().kind == -1);  // the camera block comes first
  CameraPoseQ T;
  T.r_wc = xc.segment<3>(0);
  T.q_wc = xc.segment<4>(3);
  int compared = 0;
  for (const StateBlock& b : s.blocks()) {
    if (b.kind < 0) continue;  // camera, pose clones
    LandmarkPrediction pr;
    const LandmarkModel& model = landmarkModel(static_cast<LandmarkKind>(b.kind));
    if (!model.predict(w.cam, T, s.segment(b.id), &pr)) continue;
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(2, n);
    H.block<2, 7>(0, s.blocks().front().offset) = pr.J_uv_cam;
    H.block(0, b.offset, 2, b.size) = pr.J_uv_x;
    const Eigen::Matrix2d S = H * s.P() * H.transpose() + sigma * sigma * Eigen::Matrix2d::Identity();
    for (const MeasurementPrediction& m : pred) {
      if ((m.uv - pr.uv).norm() > 1e-9) continue;
      CHECK((m.S - S).norm() <= 1e-9 * S.norm());
      ++compared;
    }
  }
  CHECK(compared == static_cast<int>(pred.size()));
}

TEST_CASE("predicted innovations of a consistent run are chi-square with 2 dof on average", "[monoslam][statistical]") {
  // 60 frames, 1 px noise, seed 32: the mean of d^T S^-1 d over all measured map features
  // (about 2000 values) lies within 2 +- 0.25 (its standard error is about 0.05 if the
  // innovations were independent; they are not quite, hence the margin).
  Rng rng(32);
  const WallRun w = makeWall(rng);
  MonoSlam f = makeFilter(w);
  double sum = 0.0;
  int count = 0;
  for (int k = 0; k < 60; ++k) {
    const double t = k / 30.0;
    f.predict(t);
    const Frame z = w.measure(k, t, rng);
    std::map<int, Eigen::Vector2d> by_id;
    for (const FeatureMeasurement& m : z.features) by_id[m.id] = m.uv;
    for (const MeasurementPrediction& p : f.predictMeasurements(1.0)) {
      const auto it = by_id.find(p.id);
      if (it == by_id.end() || k < 5) continue;
      const Eigen::Vector2d d = it->second - p.uv;
      sum += d.dot(p.S.ldlt().solve(d));
      ++count;
    }
    f.update(z);
    REQUIRE(!f.diverged());
  }
  REQUIRE(count > 500);
  INFO("mean chi-square " << sum / count << " over " << count);
  CHECK(std::abs(sum / count - 2.0) < 0.25);
}
