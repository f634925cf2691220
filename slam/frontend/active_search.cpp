#include "slam/frontend/active_search.hpp"

#include <algorithm>

#include "slam/geometry/pinhole.hpp"
#include "slam/geometry/plane_warp.hpp"

namespace slam {

ActiveSearchEstimator::ActiveSearchEstimator(const Pinhole& cam, const FrontEndOptions& frontend,
                                             const ActiveSearchOptions& options, std::unique_ptr<Estimator> inner)
    : cam_(cam), options_(options), frontend_(frontend), inner_(std::move(inner)) {
  first_new_id_ = next_new_id_ = options_.id_base;
  if (options_.mask) mask_ = std::make_unique<detection::MovingObjectMask>(cam_.K(), *options_.mask);
}

void ActiveSearchEstimator::applyMask(const ImageFrame& image, Frame* frame) {
  // The pose of this image: the estimator's prediction (no update yet), or the one given.
  const std::optional<CameraEstimate> c = inner_->camera();
  if (!image.mask_pose && !c) return;
  const SE3 T_wc = image.mask_pose ? *image.mask_pose : c->T_wc;
  detection::ImageU8 grey(image.image->width, image.image->height, 1);
  grey.data = image.image->pixels;
  mask_->process(grey, T_wc.R, T_wc.t, image.mask_depth);
  std::vector<FeatureMeasurement> kept;
  kept.reserve(frame->features.size());
  for (const FeatureMeasurement& m : frame->features) {
    if (m.id < options_.id_base) {  // fiducials are not image tracks
      kept.push_back(m);
      continue;
    }
    const bool inside = mask_->inside(m.uv.x(), m.uv.y());
    const FeatureRole role = inner_->role(m.id);
    int& run = inside_run_[m.id];
    run = inside ? run + 1 : 0;
    const bool called = run >= options_.mask_frames && role != FeatureRole::Tracked;
    if (called) masked_ids_.insert(m.id);
    if (!options_.mask_gates || role == FeatureRole::Tracked) {
      kept.push_back(m);
    } else if (role == FeatureRole::Mapped || role == FeatureRole::KnownTarget) {
      if (inside) ++mask_counts_.held_mapped;
      else kept.push_back(m);
    } else if (called || withheld_ids_.count(m.id)) {
      // Not mapped and called moving: never initialised.
      if (withheld_ids_.insert(m.id).second) ++mask_counts_.withheld_new;
    } else if (!inside) {
      kept.push_back(m);
    }
  }
  frame->features = std::move(kept);
}

bool ActiveSearchEstimator::process(const SensorEvent& event) {
  const auto* image = std::get_if<ImageFrame>(&event.data);
  if (!image) return inner_->process(event);
  predictions_.clear();
  last_.features.clear();
  first_new_id_ = next_new_id_;
  if (inner_->health().diverged) return true;
  SensorEvent frame_event;
  frame_event.t = event.t;
  frame_event.sensor = event.sensor;
  Frame tracked = track(*image);
  tracked_.assign(tracked.features.begin(), tracked.features.end());
  if (mask_) applyMask(*image, &tracked);
  frame_event.data = std::move(tracked);
  last_ = std::get<Frame>(frame_event.data);
  inner_->process(frame_event);
  if (!inner_->health().diverged) {
    // Where each new track was detected from: the camera estimate of its first frame.
    const std::optional<CameraEstimate> c = inner_->camera();
    for (const FeatureMeasurement& m : last_.features)
      if (c && detectedInLastFrame(m.id)) detected_from_[m.id] = {c->T_wc, m.uv};
  }
  // The front end stops following what the estimator has no more use for.
  std::vector<int> drop;
  for (const FeatureTrack& t : frontend_.tracks())
    if (inner_->discarded(t.id + options_.id_base) || withheld_ids_.count(t.id + options_.id_base)) drop.push_back(t.id);
  for (const int id : drop) inside_run_.erase(id + options_.id_base);
  for (const int id : drop) frontend_.drop(id);
  return true;
}

Frame ActiveSearchEstimator::track(const ImageFrame& image) {
  const double sigma = frontend_.options().pixel_sigma_px;
  const std::optional<CameraEstimate> before = inner_->camera();
  predictions_ = inner_->predictMeasurements(image.t, sigma);
  const std::optional<CameraEstimate> predicted = inner_->camera();

  // Template warps (MonoSLAM's): each map feature's patch taken as a plane through its
  // estimated point facing the camera it was detected from, carried to the predicted view.
  std::map<int, Eigen::Matrix2d> warps;
  if (frontend_.options().warp_template && !predictions_.empty() && predicted) {
    for (const LandmarkEstimate& l : inner_->landmarks()) {
      const auto fp = detected_from_.find(l.id);
      if (!l.euclidean || fp == detected_from_.end()) continue;
      const Vec3 n = fp->second.first.t - l.p_w;
      if (!(n.norm() > 1e-6)) continue;
      warps[l.id] = planeInducedAffine(cam_, fp->second.first, predicted->T_wc, l.p_w, n, fp->second.second);
    }
  }

  // Search regions in the front end's ids: the estimator's predictions first, then a window
  // for every other live track (a circle of search_radius: S = (radius / gate)^2 I) around
  // its last pixel turned by the predicted rotation (points at infinity).
  std::vector<SearchRegion> regions;
  regions.reserve(predictions_.size() + frontend_.tracks().size());
  for (const MeasurementPrediction& p : predictions_) {
    if (p.id < options_.id_base) continue;
    SearchRegion r;
    r.id = p.id - options_.id_base;
    r.centre = p.uv;
    r.S = p.S;
    if (const auto w = warps.find(p.id); w != warps.end()) r.A = w->second;
    regions.push_back(r);
  }
  const std::size_t predicted_regions = regions.size();
  if (before && predicted) {
    const Mat3 R_turn = predicted->T_wc.R.transpose() * before->T_wc.R;
    const double g = options_.search_radius_px / frontend_.options().gate_sigma;
    for (const FeatureTrack& t : frontend_.tracks()) {
      const Vec3 d = R_turn * backProject(cam_, t.uv);
      if (!(d.z() > 1e-6)) continue;
      const auto end = regions.begin() + static_cast<std::ptrdiff_t>(predicted_regions);
      if (std::any_of(regions.begin(), end, [&t](const SearchRegion& r) { return r.id == t.id; })) continue;
      SearchRegion r;
      r.id = t.id;
      r.centre = project(cam_, d);
      r.S = Eigen::Matrix2d::Identity() * g * g;
      regions.push_back(r);
    }
  }
  Frame tracked;
  {
    ScopedTimer timer(&frontend_seconds_);
    tracked = frontend_.track(*image.image, image.index, image.t, regions);
  }
  Frame out;
  out.index = image.index;
  out.t = image.t;
  if (image.fiducials) out.features = *image.fiducials;
  for (FeatureMeasurement m : tracked.features) {
    m.id += options_.id_base;
    next_new_id_ = std::max(next_new_id_, m.id + 1);
    out.features.push_back(m);
  }
  return out;
}

}  // namespace slam
