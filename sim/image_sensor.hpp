#pragma once
// sim::ImageSensor: the image mode of a run (`sensor: image`). Each frame the world is
// rendered off-screen (render::GlRenderer) at the true camera pose, turned grey and tracked
// by the image front end (slam::FrontEnd) inside the search regions the estimator predicts.
// The measurements carry the front end's ids (offset by kImageFeatureIdBase); the truth of
// each track is fixed at its detection from the depth and id buffers (render::pixelTruth):
// the surface it lies on and its point, in the world for a static surface or in the
// object's frame for a moving object, so that it moves with the object. Apart from the
// measurements, every frame's truth per measurement: the true projection of the track's
// point, the error, and whether the tracked pixel shows another surface (a mismatch).
// docs/image-mode.md.

#include <Eigen/Core>
#include <map>
#include <memory>
#include <vector>

#include "render/gl/gl_renderer.hpp"
#include "sim/scenario.hpp"
#include "sim/scoring/image_tracking.hpp"
#include "sim/world.hpp"
#include "slam/core/frame.hpp"
#include "slam/frontend/active_search.hpp"

namespace sim {

/// Front-end track k is feature id kImageFeatureIdBase + k, clear of the known target's ids
/// (0 .. targets - 1, which the projection sensor keeps measuring as a fiducial).
constexpr int kImageFeatureIdBase = slam::kFrontEndIdBase;

/// The renderer settings of image mode: textures from the scenario's seed at its
/// sensor.texels_per_m (also what `slambot export` renders with).
render::GlRendererOptions rendererOptions(const Scenario& s);

class ImageSensor {
 public:
  /// The renderer of the world's static geometry (textures from the scenario's seed). Throws
  /// std::runtime_error without OSMesa.
  ImageSensor(const Scenario& scenario, const World& world);
  ~ImageSensor();

  /// Render the world as it is now, seen from the true pose T_wc; the grey image is what an
  /// image front end (slam::ActiveSearchEstimator) tracks.
  const slam::GrayImage& render(const World& world, const slam::SE3& T_wc);

  /// The truth of the front end's measurements of the rendered frame (ids from
  /// kImageFeatureIdBase; others are ignored): a track's truth is fixed at its first
  /// measurement from the depth and id buffers; truth() then holds one record per such
  /// measurement, in their order.
  void recordTruth(const World& world, int frame_index, const slam::SE3& T_wc,
                   const std::vector<slam::FeatureMeasurement>& measurements);

  const std::vector<ImageMeasurementTruth>& truth() const { return truth_; }

  /// Position and velocity [p_w ; v_w] of feature id's tracked point now and its object (-1
  /// static). False for an id that is not an image feature or a track without truth.
  bool featureState(const World& world, int id, Eigen::Matrix<double, 6, 1>* y, int* object) const;
  /// The truth of a track (nullptr for an unknown id).
  const ImageTrackTruth* track(int id) const;

  const render::RenderedImage& image() const { return image_; }
  /// Every track seen so far, by feature id (for track-length statistics).
  const std::vector<std::pair<int, ImageTrackTruth>>& tracks() const { return tracks_; }
  double renderSeconds() const { return render_seconds_; }

 private:
  ImageTrackTruth* trackMutable(int id);
  Scenario scenario_;
  std::unique_ptr<render::GlRenderer> renderer_;
  render::RenderedImage image_;
  slam::GrayImage grey_;
  std::vector<std::pair<int, ImageTrackTruth>> tracks_;  // sorted by id (ids only grow)
  std::vector<ImageMeasurementTruth> truth_;
  double render_seconds_ = 0.0;
};

/// Grey levels (0.299 R + 0.587 G + 0.114 B, rounded, in 8-bit fixed point) of an RGB image.
slam::GrayImage greyFromRgb(const render::RenderedImage& image);

}  // namespace sim
