#pragma once
// The idealized camera: pinhole projection of the scene's points with Gaussian pixel noise,
// image bounds, depth limits, occlusion by solids, dropouts and outliers. Truth about each
// measurement is returned beside the frame, for the scorer only.

#include <vector>

#include "render/scene.hpp"
#include "slam/core/frame.hpp"
#include "slam/util/rng.hpp"

namespace render {

struct ProjectionOptions {
  double margin = 0.0;         ///< a point within this many pixels of the border is not seen [px]; typical 0-10
  double min_depth = 0.1;      ///< nearest depth seen, along the optical axis [m]; typical 0.1
  double max_depth = 50.0;     ///< farthest depth seen [m]; typical 20-100
  bool occlusion = true;       ///< solids hide points behind them
  double pixel_sigma = 1.0;    ///< Gaussian noise per axis [px]; typical 0.5-1
  double dropout = 0.0;        ///< probability that a visible point gives no measurement; typical 0-0.1
  double outlier_rate = 0.0;   ///< probability that a measurement is replaced by a uniform pixel; typical 0-0.05
  /// Where an outlier's pixel is drawn: 0, uniform over the image; r > 0, uniform in the disc of
  /// radius r [px] around the point's true projection (clamped to the image), as a mismatch of
  /// active search lands inside its search region; typical 5-20.
  double outlier_radius = 0.0;
  /// Distance along a sight line within which hitting a solid is taken as reaching the point
  /// itself (points lie on solid surfaces) [m].
  double occlusion_tolerance = 1e-6;
};

/// Why a scene point did or did not produce a measurement.
enum class Visibility { Measured, Dropped, OutOfImage, OutOfDepth, Occluded };

/// Truth about one measurement, parallel to Frame::features.
struct MeasurementTruth {
  int id = -1;
  int object = -1;             ///< moving object index, -1 static
  bool moving = false;
  bool outlier = false;        ///< the pixel is a uniform draw (ProjectionOptions::outlier_radius), not the point's projection
  Eigen::Vector2d uv_true{0, 0};  ///< noise-free projection [px]
  double depth = 0.0;          ///< depth along the optical axis [m]
};

struct FrameTruth {
  std::vector<MeasurementTruth> measurements;  ///< parallel to Frame::features
  int out_of_image = 0;        ///< points in front of the camera but outside the image
  int out_of_depth = 0;        ///< points behind, too near or too far
  int occluded = 0;            ///< points hidden by a solid
  int dropped = 0;             ///< visible points lost to dropout
};

/// Random streams the sensor draws from, each owned by the caller.
struct SensorStreams {
  slam::Rng* noise;
  slam::Rng* dropout;
  slam::Rng* outliers;
};

class ProjectionSensor {
 public:
  explicit ProjectionSensor(const ProjectionOptions& options);

  /// Measure the scene. The frame lists measurements sorted by id; truth is parallel to it.
  /// Each point draws from the streams in a fixed order (dropout, outlier, noise) whether or
  /// not it is seen, so a point's noise does not depend on which other points are visible.
  slam::Frame measure(const Scene& scene, SensorStreams streams, FrameTruth* truth = nullptr) const;

  /// Whether a point of the scene is visible, ignoring noise, dropout and outliers.
  Visibility visibility(const Scene& scene, const Eigen::Vector3d& p_w, Eigen::Vector2d* uv = nullptr,
                        double* depth = nullptr) const;

  const ProjectionOptions& options() const { return options_; }

 private:
  ProjectionOptions options_;
};

}  // namespace render
