// The projection sensor: agreement with OpenCV's projection, bounds, depth, occlusion,
// noise statistics, dropout and outliers.
#include <catch2/catch.hpp>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <vector>

#include "render/projection_sensor.hpp"
#include "slam/geometry/so3.hpp"

namespace {

render::Scene sceneWithGrid(const slam::SE3& T_wc) {
  render::Scene sc;
  sc.camera = slam::Pinhole{};
  sc.camera.fx = 520.3;
  sc.camera.fy = 515.7;
  sc.camera.cx = 318.2;
  sc.camera.cy = 241.9;
  sc.T_wc = T_wc;
  int id = 0;
  for (int i = -6; i <= 6; ++i)
    for (int j = -4; j <= 4; ++j)
      for (double z : {2.0, 5.0, 11.0}) {
        const Eigen::Vector3d p_c(0.3 * i * z / 2.0, 0.3 * j * z / 2.0, z);
        sc.points.push_back({id++, T_wc.R * p_c + T_wc.t, -1});
      }
  return sc;
}

struct Streams {
  slam::Rng noise{1, 0, "noise"}, dropout{1, 0, "dropout"}, outliers{1, 0, "outliers"};
  render::SensorStreams get() { return {&noise, &dropout, &outliers}; }
};

slam::SE3 somePose() {
  slam::SE3 T;
  T.R = slam::so3Exp(Eigen::Vector3d(0.3, -1.1, 0.4));
  T.t = Eigen::Vector3d(1.0, -2.0, 1.5);
  return T;
}

}  // namespace

TEST_CASE("noise-free projection agrees with cv::projectPoints to 1e-9 px", "[projection][unit]") {
  const slam::SE3 T_wc = somePose();
  render::Scene sc = sceneWithGrid(T_wc);
  render::ProjectionOptions opt;
  opt.pixel_sigma = 0.0;
  opt.occlusion = false;
  opt.max_depth = 100.0;
  render::ProjectionSensor sensor(opt);
  Streams st;
  render::FrameTruth truth;
  const slam::Frame frame = sensor.measure(sc, st.get(), &truth);
  REQUIRE(frame.features.size() > 100);

  // OpenCV maps world to camera: rvec, tvec of T_cw.
  const Eigen::Matrix3d R_cw = T_wc.R.transpose();
  const Eigen::Vector3d t_cw = -R_cw * T_wc.t;
  cv::Mat R(3, 3, CV_64F), K = cv::Mat::eye(3, 3, CV_64F), rvec, tvec(3, 1, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R.at<double>(r, c) = R_cw(r, c);
    tvec.at<double>(r) = t_cw(r);
  }
  cv::Rodrigues(R, rvec);
  K.at<double>(0, 0) = sc.camera.fx;
  K.at<double>(1, 1) = sc.camera.fy;
  K.at<double>(0, 2) = sc.camera.cx;
  K.at<double>(1, 2) = sc.camera.cy;
  std::vector<cv::Point3d> obj;
  for (const auto& f : frame.features) {
    const Eigen::Vector3d& p = sc.points[static_cast<std::size_t>(f.id)].p_w;
    obj.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<cv::Point2d> img;
  cv::projectPoints(obj, rvec, tvec, K, cv::noArray(), img);
  double worst = 0.0;
  for (std::size_t i = 0; i < img.size(); ++i) {
    worst = std::max(worst, std::abs(frame.features[i].uv.x() - img[i].x));
    worst = std::max(worst, std::abs(frame.features[i].uv.y() - img[i].y));
    CHECK(frame.features[i].uv.x() == truth.measurements[i].uv_true.x());
  }
  INFO("worst difference " << worst << " px");
  CHECK(worst < 1e-9);
}

TEST_CASE("image bounds, margin and depth limits", "[projection][unit]") {
  render::Scene sc;
  sc.T_wc = slam::SE3::Identity();  // camera at the origin looking along world z
  const slam::Pinhole& cam = sc.camera;
  auto at = [&](double u, double v, double z) {
    return Eigen::Vector3d((u - cam.cx) / cam.fx * z, (v - cam.cy) / cam.fy * z, z);
  };
  sc.points = {{0, at(320, 240, 5), -1},  {1, at(-0.49, 10, 5), -1}, {2, at(-0.51, 10, 5), -1},
               {3, at(639.49, 10, 5), -1}, {4, at(3.0, 10, 5), -1},   {5, at(320, 240, 0.05), -1},
               {6, at(320, 240, 60), -1},  {7, Eigen::Vector3d(0, 0, -5), -1}};
  render::ProjectionOptions opt;
  opt.pixel_sigma = 0.0;
  render::ProjectionSensor sensor(opt);
  CHECK(sensor.visibility(sc, sc.points[0].p_w) == render::Visibility::Measured);
  CHECK(sensor.visibility(sc, sc.points[1].p_w) == render::Visibility::Measured);
  CHECK(sensor.visibility(sc, sc.points[2].p_w) == render::Visibility::OutOfImage);
  CHECK(sensor.visibility(sc, sc.points[3].p_w) == render::Visibility::Measured);
  CHECK(sensor.visibility(sc, sc.points[5].p_w) == render::Visibility::OutOfDepth);
  CHECK(sensor.visibility(sc, sc.points[6].p_w) == render::Visibility::OutOfDepth);
  CHECK(sensor.visibility(sc, sc.points[7].p_w) == render::Visibility::OutOfDepth);
  render::ProjectionOptions with_margin = opt;
  with_margin.margin = 4.0;
  render::ProjectionSensor sensor_m(with_margin);
  CHECK(sensor_m.visibility(sc, sc.points[4].p_w) == render::Visibility::OutOfImage);
  CHECK(sensor_m.visibility(sc, sc.points[1].p_w) == render::Visibility::OutOfImage);
  CHECK(sensor.visibility(sc, sc.points[4].p_w) == render::Visibility::Measured);

  Streams st;
  render::FrameTruth truth;
  const slam::Frame f = sensor.measure(sc, st.get(), &truth);
  CHECK(f.features.size() == 4);
  CHECK(truth.out_of_image == 1);
  CHECK(truth.out_of_depth == 3);
}

TEST_CASE("occlusion by boxes and cylinders, points on a solid's near face stay visible", "[projection][occlusion][unit]") {
  render::Scene sc;
  sc.T_wc.R = slam::rotY(M_PI / 2) * slam::rotZ(-M_PI / 2);  // look along world +x, y down = -z
  sc.T_wc.t = Eigen::Vector3d(0, 0, 1.0);
  REQUIRE((sc.T_wc.R * Eigen::Vector3d(0, 0, 1) - Eigen::Vector3d(1, 0, 0)).norm() < 1e-12);
  render::Solid box;
  box.shape = render::Solid::Shape::Box;
  box.T_ws.t = Eigen::Vector3d(5, 0, 0);
  box.size = Eigen::Vector3d(1.0, 1.0, 2.0);
  render::Solid cyl;
  cyl.shape = render::Solid::Shape::Cylinder;
  cyl.T_ws.t = Eigen::Vector3d(5, 2, 0);
  cyl.size = Eigen::Vector3d(0.5, 0.5, 2.0);
  sc.solids = {box, cyl};
  render::ProjectionOptions opt;
  render::ProjectionSensor sensor(opt);
  using V = render::Visibility;
  CHECK(sensor.visibility(sc, Eigen::Vector3d(4.5, 0.0, 1.0)) == V::Measured);   // near face of the box
  CHECK(sensor.visibility(sc, Eigen::Vector3d(5.5, 0.0, 1.0)) == V::Occluded);   // far face: hidden by the box itself
  CHECK(sensor.visibility(sc, Eigen::Vector3d(8.0, 0.0, 1.0)) == V::Occluded);   // behind the box
  CHECK(sensor.visibility(sc, Eigen::Vector3d(8.0, 0.0, 3.5)) == V::Measured);   // seen over it: z = 2.41 at x = 4.5
  CHECK(sensor.visibility(sc, Eigen::Vector3d(8.0, 0.0, 2.5)) == V::Occluded);   // grazes the top: z = 1.84 at x = 4.5
  CHECK(sensor.visibility(sc, Eigen::Vector3d(8.0, 3.2, 1.0)) == V::Occluded);   // behind the cylinder
  CHECK(sensor.visibility(sc, Eigen::Vector3d(5.0, 1.5, 1.0)) == V::Measured);   // on the cylinder, facing the camera
  CHECK(sensor.visibility(sc, Eigen::Vector3d(5.0, 2.5, 1.0)) == V::Occluded);   // on its far side
  CHECK(sensor.visibility(sc, Eigen::Vector3d(8.0, -1.0, 1.0)) == V::Measured);  // past the box's side
  render::ProjectionOptions no_occ = opt;
  no_occ.occlusion = false;
  CHECK(render::ProjectionSensor(no_occ).visibility(sc, Eigen::Vector3d(8.0, 0.0, 1.0)) == V::Measured);
  // A camera inside a solid (riding it) is not blinded by it.
  render::Scene inside = sc;
  inside.T_wc.t = Eigen::Vector3d(5.0, 0.0, 1.0);
  CHECK(sensor.visibility(inside, Eigen::Vector3d(8.0, 0.0, 1.0)) == V::Measured);
}

TEST_CASE("pixel noise has the configured sigma, dropout and outliers their rates", "[projection][statistical]") {
  // 30 frames x 351 points, seeds fixed. Noise sd estimate from ~10000 x 2 samples has
  // relative sd 0.5%; allow 3%. Rates: binomial sd ~0.002-0.003; allow 5 sd.
  const slam::SE3 T_wc = somePose();
  render::Scene sc = sceneWithGrid(T_wc);
  render::ProjectionOptions opt;
  opt.pixel_sigma = 0.8;
  opt.occlusion = false;
  opt.max_depth = 100;
  opt.dropout = 0.1;
  opt.outlier_rate = 0.05;
  render::ProjectionSensor sensor(opt);
  Streams st;
  double s2 = 0;
  long n = 0, outliers = 0, dropped = 0, visible = 0;
  for (int k = 0; k < 30; ++k) {
    render::FrameTruth truth;
    const slam::Frame f = sensor.measure(sc, st.get(), &truth);
    visible += static_cast<long>(f.features.size()) + truth.dropped;
    dropped += truth.dropped;
    for (std::size_t i = 0; i < f.features.size(); ++i) {
      if (truth.measurements[i].outlier) {
        ++outliers;
        continue;
      }
      s2 += (f.features[i].uv - truth.measurements[i].uv_true).squaredNorm();
      n += 2;
      CHECK(f.features[i].sigma == 0.8);
    }
  }
  const double sd = std::sqrt(s2 / n);
  CHECK(std::abs(sd / 0.8 - 1.0) < 0.03);
  const double pd = static_cast<double>(dropped) / visible;
  CHECK(std::abs(pd - 0.1) < 5 * std::sqrt(0.1 * 0.9 / visible));
  const double measured = static_cast<double>(visible - dropped);
  CHECK(std::abs(outliers / measured - 0.05) < 5 * std::sqrt(0.05 * 0.95 / measured));
}

TEST_CASE("a point's noise does not depend on which other points are visible", "[projection][unit]") {
  const slam::SE3 T_wc = somePose();
  render::Scene sc = sceneWithGrid(T_wc);
  render::ProjectionOptions opt;
  opt.max_depth = 100;
  render::ProjectionSensor near_far(opt);
  opt.max_depth = 6.0;  // hides the z = 11 points
  render::ProjectionSensor near_only(opt);
  Streams a, b;
  const slam::Frame fa = near_far.measure(sc, a.get());
  const slam::Frame fb = near_only.measure(sc, b.get());
  REQUIRE(fb.features.size() < fa.features.size());
  std::size_t j = 0;
  for (const auto& m : fb.features) {
    while (fa.features[j].id != m.id) ++j;
    CHECK(fa.features[j].uv == m.uv);
  }
}

TEST_CASE("outlier_radius: outliers uniform in the disc around the true projection, nothing else changes",
          "[projection][unit]") {
  // 40 frames, rate 0.2, the same streams with radius 0 and radius 8 px: the same points are
  // outliers, every other pixel is bit-identical, each outlier lies within 8 px of its true
  // projection (in the image), and their mean squared distance is r^2 / 2 = 32 px^2 within
  // 10% (~1400 outliers: relative sd of the mean about 2%). With radius 0 most lie farther.
  const slam::SE3 T_wc = somePose();
  render::Scene sc = sceneWithGrid(T_wc);
  render::ProjectionOptions opt;
  opt.occlusion = false;
  opt.max_depth = 100;
  opt.outlier_rate = 0.2;
  render::ProjectionOptions near = opt;
  near.outlier_radius = 8.0;
  const render::ProjectionSensor uniform_sensor(opt), near_sensor(near);
  Streams a, b;
  long outliers = 0, far = 0;
  double d2 = 0.0;
  for (int k = 0; k < 40; ++k) {
    render::FrameTruth ta, tb;
    const slam::Frame fa = uniform_sensor.measure(sc, a.get(), &ta);
    const slam::Frame fb = near_sensor.measure(sc, b.get(), &tb);
    REQUIRE(fa.features.size() == fb.features.size());
    for (std::size_t i = 0; i < fa.features.size(); ++i) {
      REQUIRE(ta.measurements[i].outlier == tb.measurements[i].outlier);
      if (!tb.measurements[i].outlier) {
        CHECK(fa.features[i].uv == fb.features[i].uv);
        continue;
      }
      ++outliers;
      const double d = (fb.features[i].uv - tb.measurements[i].uv_true).norm();
      CHECK(d <= 8.0 + 1e-12);
      CHECK(fb.features[i].uv.x() >= -0.5);
      CHECK(fb.features[i].uv.x() <= sc.camera.width - 0.5);
      d2 += d * d;
      if ((fa.features[i].uv - ta.measurements[i].uv_true).norm() > 8.0) ++far;
    }
  }
  REQUIRE(outliers > 1000);
  CHECK(d2 / outliers == Approx(32.0).epsilon(0.10));
  CHECK(far > 0.9 * outliers);
}
