#pragma once
// The image front end as a stage in front of an estimator: an ImageFrame event is turned
// into the camera frame the estimator takes, by MonoSLAM's active search. Each image, the
// estimator is propagated to its time and asked where its features should appear (predicted
// pixel and innovation covariance); the front end searches each in its gate ellipse, with the
// template warped by the plane through the estimated point facing the camera it was detected
// from; tracks the estimator does not predict (candidates, moving features) are searched in a
// window around their last pixel turned by the predicted camera rotation. The measurements
// carry the front end's ids (offset by id_base, clear of other sensors' ids) and follow the
// fiducials given with the image. After the update, tracks the estimator has no more use for
// are dropped. The same code runs on rendered and on real images. docs/image-mode.md.

#include <map>
#include <memory>
#include <optional>
#include <set>
#include <vector>

#include "slam/detection/moving_object_mask.hpp"
#include "slam/estimator/estimator.hpp"
#include "slam/frontend/feature_frontend.hpp"

namespace slam {

/// Front-end track k is feature id kFrontEndIdBase + k: clear of the ids of a projection
/// sensor or a known target (0 .. 2^20 - 1).
constexpr int kFrontEndIdBase = 1 << 20;

struct ActiveSearchOptions {
  /// Radius of the search window of a track the estimator does not predict, centred on its
  /// last pixel moved by the predicted camera rotation [px]; typical 10-15.
  double search_radius_px = 12.0;
  int id_base = kFrontEndIdBase;  ///< feature id of front-end track 0
  /// A moving-object mask computed on every image (docs/detection.md, section 6); unset: none.
  std::optional<detection::MovingObjectMaskOptions> mask;
  /// With a mask: keep the tracks inside it from the estimator (false: the mask is computed
  /// and reported only). A track the estimator has not mapped is not given to it while it lies
  /// inside the mask, and after `mask_frames` consecutive frames inside it never will be (it is
  /// dropped: not initialised); a mapped feature inside the mask is held out of that frame's
  /// update; a feature the estimator tracks as moving is given as usual.
  bool mask_gates = false;
  /// Consecutive frames inside the mask after which a track is called moving; typical 2-5.
  int mask_frames = 3;
};

/// What the mask did to the tracks over a run.
struct MaskGateCounts {
  long held_mapped = 0;   ///< measurements of mapped features held out of the update
  long withheld_new = 0;  ///< tracks never given to the estimator (inside the mask before being mapped)
};

class ActiveSearchEstimator : public Estimator {
 public:
  /// The front end claims FrontEndOptions::pixel_sigma_px for its measurements, and the
  /// estimator's search regions are predicted for that sd.
  ActiveSearchEstimator(const Pinhole& cam, const FrontEndOptions& frontend, const ActiveSearchOptions& options,
                        std::unique_ptr<Estimator> inner);

  Estimator& inner() { return *inner_; }
  const Estimator& inner() const { return *inner_; }
  const FrontEnd& frontEnd() const { return frontend_; }
  /// What the estimator got from the last image: the fiducials, then the tracks.
  const Frame& lastFrame() const { return last_; }
  /// The estimator's search regions of the last image (feature ids).
  const std::vector<MeasurementPrediction>& lastPredictions() const { return predictions_; }
  /// True if feature id's first measurement was in the last image.
  bool detectedInLastFrame(int id) const { return id >= first_new_id_ && id < next_new_id_; }
  /// Wall-clock seconds in the front end (not deterministic).
  double frontEndSeconds() const { return frontend_seconds_; }
  /// Every track measured in the last image, whether given to the estimator or not (without a
  /// gating mask: the tracks of lastFrame()).
  const std::vector<FeatureMeasurement>& lastTracked() const { return tracked_; }
  /// The moving-object mask (null without one).
  const detection::MovingObjectMask* mask() const { return mask_.get(); }
  /// Feature ids the mask has called moving: inside it for ActiveSearchOptions::mask_frames
  /// consecutive frames (before being mapped, or while mapped).
  const std::set<int>& maskedIds() const { return masked_ids_; }
  const MaskGateCounts& maskCounts() const { return mask_counts_; }

  std::string name() const override { return inner_->name(); }
  void advance(double t) override { inner_->advance(t); }
  bool process(const SensorEvent& event) override;
  std::vector<MeasurementPrediction> predictMeasurements(double t, double pixel_sigma) override {
    return inner_->predictMeasurements(t, pixel_sigma);
  }
  bool discarded(int id) const override { return inner_->discarded(id); }
  FeatureRole role(int id) const override { return inner_->role(id); }
  std::optional<CameraEstimate> camera() const override { return inner_->camera(); }
  std::vector<LandmarkEstimate> landmarks() const override { return inner_->landmarks(); }
  bool tracksMovingFeatures() const override { return inner_->tracksMovingFeatures(); }
  std::vector<TrackerEstimate> trackers() const override { return inner_->trackers(); }
  const EgoMotion* lastEgoMotion() const override { return inner_->lastEgoMotion(); }
  bool classifies() const override { return inner_->classifies(); }
  const ClassificationRecord* classification(int id) const override { return inner_->classification(id); }
  std::vector<ClassificationRecord> classifications() const override { return inner_->classifications(); }
  EstimatorFrameReport frameReport() const override { return inner_->frameReport(); }
  EstimatorHealth health() const override { return inner_->health(); }

 private:
  Frame track(const ImageFrame& image);
  /// The mask of the image and the tracks it keeps from the estimator (removed from `frame`).
  void applyMask(const ImageFrame& image, Frame* frame);
  Pinhole cam_;
  ActiveSearchOptions options_;
  FrontEnd frontend_;
  std::unique_ptr<Estimator> inner_;
  std::vector<MeasurementPrediction> predictions_;
  Frame last_;
  std::map<int, std::pair<SE3, Eigen::Vector2d>> detected_from_;  // feature id -> (camera estimate, pixel)
  int first_new_id_ = 0, next_new_id_ = 0;  // feature ids detected in the last image: [first, next)
  double frontend_seconds_ = 0.0;
  std::unique_ptr<detection::MovingObjectMask> mask_;
  std::vector<FeatureMeasurement> tracked_;
  std::set<int> masked_ids_;    // feature ids the mask called moving
  std::set<int> withheld_ids_;  // ... of which those never given to the estimator
  std::map<int, int> inside_run_;  // feature id -> consecutive frames inside the mask
  MaskGateCounts mask_counts_;
};

}  // namespace slam
