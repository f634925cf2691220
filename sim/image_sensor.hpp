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
#include <memory>
#include <vector>

#include "render/gl/gl_renderer.hpp"
#include "sim/scenario.hpp"
#include "sim/scoring/image_tracking.hpp"
#include "sim/world.hpp"
#include "slam/core/frame.hpp"
#include "slam/frontend/feature_frontend.hpp"

namespace sim {

/// Front-end track k is feature id kImageFeatureIdBase + k, clear of the known target's ids
/// (0 .. targets - 1, which the projection sensor keeps measuring as a fiducial).
constexpr int kImageFeatureIdBase = 1 << 20;

class ImageSensor {
 public:
  /// The renderer of the world's static geometry (textures from the scenario's seed) and the
  /// front end with the scenario's settings. Throws std::runtime_error without OSMesa.
  ImageSensor(const Scenario& scenario, const World& world);
  ~ImageSensor();

  /// Render the world as it is now, seen from the true pose T_wc, and track: features
  /// with a prediction are searched in its gate ellipse (ids are feature ids), others in a
  /// window of SensorConfig::search_radius around `fallback` centres (feature id ->
  /// predicted pixel, e.g. the last pixel moved by the predicted rotation) or around their
  /// last pixel. Returns the front end's measurements with feature ids, sorted by id; truth()
  /// then holds their truth, in the same order.
  slam::Frame measure(const World& world, int frame_index, double t, const slam::SE3& T_wc,
                      const std::vector<slam::MeasurementPrediction>& predictions,
                      const std::vector<std::pair<int, Eigen::Vector2d>>& fallback);

  const std::vector<ImageMeasurementTruth>& truth() const { return truth_; }

  /// Position and velocity [p_w ; v_w] of feature id's tracked point now and its object (-1
  /// static). False for an id that is not an image feature or a track without truth.
  bool featureState(const World& world, int id, Eigen::Matrix<double, 6, 1>* y, int* object) const;
  /// The truth of a track (nullptr for an unknown id).
  const ImageTrackTruth* track(int id) const;

  /// Stop tracking feature id (the estimator has no use for it).
  void drop(int id);
  /// The live tracks' feature ids and last pixels.
  std::vector<std::pair<int, Eigen::Vector2d>> liveTracks() const;

  const render::RenderedImage& image() const { return image_; }
  const slam::FrontEnd& frontEnd() const { return frontend_; }
  /// Every track seen so far, by feature id (for track-length statistics).
  const std::vector<std::pair<int, ImageTrackTruth>>& tracks() const { return tracks_; }
  double renderSeconds() const { return render_seconds_; }
  double frontEndSeconds() const { return frontend_seconds_; }

 private:
  ImageTrackTruth* trackMutable(int id);
  Scenario scenario_;
  std::unique_ptr<render::GlRenderer> renderer_;
  slam::FrontEnd frontend_;
  render::RenderedImage image_;
  slam::GrayImage grey_;
  std::vector<std::pair<int, ImageTrackTruth>> tracks_;  // sorted by id (ids only grow)
  std::vector<ImageMeasurementTruth> truth_;
  double render_seconds_ = 0.0, frontend_seconds_ = 0.0;
};

/// Grey levels (0.299 R + 0.587 G + 0.114 B, rounded, in 8-bit fixed point) of an RGB image.
slam::GrayImage greyFromRgb(const render::RenderedImage& image);

}  // namespace sim
