#include "render/projection_sensor.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace render {

namespace {

// An outlier's pixel from the two uniform draws (ou, ov) over the image that every point makes:
// themselves (radius 0), or, for radius r > 0, the same draws mapped to a point uniform in the
// disc of radius r around the true projection uv (radius r sqrt(a), angle 2 pi b), clamped to
// the image. The draws are the same either way, so the radius changes no other number.
Eigen::Vector2d outlierPixel(double r, const Eigen::Vector2d& uv, double ou, double ov, double w, double h) {
  if (!(r > 0.0)) return Eigen::Vector2d(ou, ov);
  const double a = (ou + 0.5) / w, b = (ov + 0.5) / h;
  const double rho = r * std::sqrt(a), phi = 2.0 * M_PI * b;
  return Eigen::Vector2d(std::clamp(uv.x() + rho * std::cos(phi), -0.5, w - 0.5),
                         std::clamp(uv.y() + rho * std::sin(phi), -0.5, h - 0.5));
}

}  // namespace

ProjectionSensor::ProjectionSensor(const ProjectionOptions& options) : options_(options) {
  assert(options_.min_depth > 0.0 && options_.min_depth < options_.max_depth);
  assert(options_.pixel_sigma >= 0.0);
}

Visibility ProjectionSensor::visibility(const Scene& scene, const Eigen::Vector3d& p_w, Eigen::Vector2d* uv_out,
                                        double* depth_out) const {
  const Eigen::Vector3d p_c = scene.T_wc.R.transpose() * (p_w - scene.T_wc.t);
  if (depth_out) *depth_out = p_c.z();
  if (!(p_c.z() >= options_.min_depth && p_c.z() <= options_.max_depth)) return Visibility::OutOfDepth;
  const Eigen::Vector2d uv = slam::project(scene.camera, p_c);
  if (uv_out) *uv_out = uv;
  if (!slam::inImage(scene.camera, uv, options_.margin)) return Visibility::OutOfImage;
  if (options_.occlusion) {
    const Eigen::Vector3d& c_w = scene.T_wc.t;
    const double length = (p_w - c_w).norm();
    // Hitting a surface within the tolerance of the point is the point itself.
    const double limit = 1.0 - options_.occlusion_tolerance / std::max(length, 1e-12);
    for (const Solid& s : scene.solids) {
      const double entry = segmentEntry(s, c_w, p_w);
      // entry == 0: the camera is inside this solid (e.g. riding it); it does not hide anything.
      if (entry > 0.0 && entry < limit) return Visibility::Occluded;
    }
  }
  return Visibility::Measured;
}

slam::Frame ProjectionSensor::measure(const Scene& scene, SensorStreams streams, FrameTruth* truth) const {
  slam::Frame frame;
  frame.index = scene.frame;
  frame.t = scene.t;
  FrameTruth local;
  FrameTruth& tr = truth ? *truth : local;
  tr = FrameTruth{};

  // Visit points in id order so the frame comes out sorted and the draws have a fixed order.
  std::vector<int> order(scene.points.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return scene.points[a].id < scene.points[b].id; });

  const double w = scene.camera.width, h = scene.camera.height;
  for (int idx : order) {
    const ScenePoint& pt = scene.points[idx];
    // Fixed draw order per point, seen or not.
    const bool drop = streams.dropout->bernoulli(options_.dropout);
    const bool outlier = streams.outliers->bernoulli(options_.outlier_rate);
    const double ou = streams.outliers->uniform(-0.5, w - 0.5);
    const double ov = streams.outliers->uniform(-0.5, h - 0.5);
    const double nu = streams.noise->normal();
    const double nv = streams.noise->normal();

    Eigen::Vector2d uv;
    double depth = 0.0;
    switch (visibility(scene, pt.p_w, &uv, &depth)) {
      case Visibility::OutOfDepth: ++tr.out_of_depth; continue;
      case Visibility::OutOfImage: ++tr.out_of_image; continue;
      case Visibility::Occluded: ++tr.occluded; continue;
      default: break;
    }
    if (drop) {
      ++tr.dropped;
      continue;
    }
    slam::FeatureMeasurement m;
    m.id = pt.id;
    m.sigma = options_.pixel_sigma;
    m.uv = outlier ? outlierPixel(options_.outlier_radius, uv, ou, ov, w, h) : Eigen::Vector2d(uv + options_.pixel_sigma * Eigen::Vector2d(nu, nv));
    frame.features.push_back(m);

    MeasurementTruth mt;
    mt.id = pt.id;
    mt.object = pt.object;
    mt.moving = pt.object >= 0;
    mt.outlier = outlier;
    mt.uv_true = uv;
    mt.depth = depth;
    tr.measurements.push_back(mt);
  }
  return frame;
}

}  // namespace render
