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
#include "tests/slam/wall_scene.hpp"

using namespace slam;
using namespace slam_test;

TEST_CASE("predictMeasurements equals the dense H P H^T + R of each visible map feature", "[monoslam][unit]") {
  Rng rng(31);
  const Wall w = makeWall(rng);
  MonoSlam f = makeFilter(w, MonoSlamOptions{});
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
  const Wall w = makeWall(rng);
  MonoSlam f = makeFilter(w, MonoSlamOptions{});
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
