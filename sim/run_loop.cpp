// The run loop: one run of a scenario's estimator over the events of a run source, scored
// frame by frame. It holds a slam::Estimator and never knows which one; the factory
// (sim/estimator_factory.cpp) decides, and the scorer (sim/scoring/scorer.cpp) compares.
#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>

#include "sim/estimation_run.hpp"
#include "sim/estimator_factory.hpp"
#include "sim/local_maps_output.hpp"
#include "sim/planar/planar_run.hpp"
#include "sim/run_source.hpp"
#include "sim/simulated_run.hpp"

namespace sim {

namespace {

void countEvent(const slam::SensorEvent& e, bool used, std::vector<SensorUse>* uses) {
  const slam::SensorKind kind = e.kind();
  auto it = std::find_if(uses->begin(), uses->end(), [&](const SensorUse& u) { return u.id == e.sensor && u.kind == kind; });
  if (it == uses->end()) it = uses->insert(uses->end(), SensorUse{e.sensor, kind, 0, 0});
  ++it->events;
  it->used += used ? 1 : 0;
}

// The mask of this frame against the id buffer (pixels of moving objects), and its report.
void scoreMask(const slam::detection::MovingObjectMask& mask, const render::RenderedImage& img, bool scored,
               MaskRunStats* st) {
  const slam::detection::MaskFrameReport& rep = mask.report();
  st->new_references += rep.new_reference ? 1 : 0;
  if (!scored) return;
  if (std::isfinite(rep.registration_rms)) {
    st->registration_rms_sum += rep.registration_rms;
    ++st->registration_frames;
  }
  ++st->frames_scored;
  const std::vector<std::uint8_t>& fg = mask.labels().labels;
  for (std::size_t p = 0; p < img.id.size() && p < fg.size(); ++p) {
    const bool object = render::surfaceObject(img.id[p]) >= 0;
    st->pixel_tp += fg[p] && object;
    st->pixel_fp += fg[p] && !object;
    st->pixel_fn += !fg[p] && object;
  }
}

}  // namespace

RunResult runEstimator(const Scenario& scenario, const RunOptions& options) {
  if (scenario.planar) {
    PlanarRun source(scenario, options.run);
    RunResult r = runFromSource(scenario, source, options);
    if (scenario.planar->box2d) {
      RunResult::PlanarBody& b = r.planar_body.emplace();
      b.collision_steps = source.collisionSteps();
      b.object_collision_steps = source.objectCollisionSteps();
      b.objects = source.objectStates();
    }
    return r;
  }
  SimulatedRun source(scenario, options.run);
  return runFromSource(scenario, source, options);
}

RunResult runFromSource(const Scenario& scenario, RunSource& source, const RunOptions& options) {
  RunResult r;
  r.run = options.run;
  const int total = source.frameCount();
  r.frames.reserve(static_cast<std::size_t>(total));

  const std::vector<slam::SensorEvent>* events = &source.next();
  EstimatorSetup setup = makeEstimator(scenario, source, options.run);
  slam::Estimator& est = *setup.estimator;
  r.estimator = est.name();
  r.truth_hooks = setup.truth_hooks;
  r.camera_estimated = setup.estimates_camera;
  r.planar = est.planarPose().has_value();
  r.gauge_fixed = setup.estimates_camera && (source.ids().targets > 0 || !setup.gauge.empty());
  r.gauge = setup.gauge;
  r.classified = est.classifies();
  ImageSensor* image = source.imageSensor();
  r.image = image != nullptr;
  if (setup.image_stage && setup.image_stage->mask()) r.mask = MaskRunStats{};
  std::set<int> ever_mapped;  // image mode: front-end tracks that were in the map
  Scorer scorer(source, options.watch_feature);
  if (options.record_trackers && est.tracksMovingFeatures()) {
    r.trackers_recorded = true;
    scorer.recordTrackers(&r.tracker_records);
  }

  while (true) {
    const int index = source.frameIndex();
    FrameMetrics m;
    m.frame = index;
    m.t = source.frameTime();
    r.truth.push_back(source.camera().T_wc);
    TrackerTrace trace;
    trace.frame = index;
    trace.t = m.t;
    if (!est.health().diverged) {
      if (setup.known_pose) {
        slam::SensorEvent pose;
        pose.t = m.t;
        pose.data = slam::KnownPose{m.t, source.camera().T_wc};
        est.process(pose);
      }
      const slam::Frame* input = nullptr;
      for (const slam::SensorEvent& e : *events) {
        const bool used = est.process(e);
        countEvent(e, used, &r.sensors);
        if (const auto* f = std::get_if<slam::Frame>(&e.data)) input = f;
      }
      if (setup.image_stage) {
        input = &setup.image_stage->lastFrame();
        image->recordTruth(*source.world(), index, source.camera().T_wc, setup.image_stage->lastTracked());
        if (const slam::detection::MovingObjectMask* mask = setup.image_stage->mask())
          scoreMask(*mask, image->image(), index >= scenario.sensor.mask_score_from_frame, &*r.mask);
        if (!est.health().diverged)
          for (const slam::LandmarkEstimate& l : est.landmarks())
            if (l.id >= kImageFeatureIdBase) ever_mapped.insert(l.id);
        for (const ImageMeasurementTruth& mt : image->truth()) r.image_measurements.push_back({index, mt});
        if (options.on_image_frame) {
          ImageFrameView v;
          v.frame = index;
          v.t = m.t;
          v.image = &image->image();
          v.T_wc = &source.camera().T_wc;
          v.measurements = input;
          v.predictions = &setup.image_stage->lastPredictions();
          v.truth = &image->truth();
          v.estimator = &est;
          v.targets = source.ids().targets;
          options.on_image_frame(v);
        }
      }
      const slam::EstimatorHealth health = est.health();
      if (health.diverged) {
        r.diverged = true;
        r.diverged_frame = index;
        r.divergence = health.reason;
      } else {
        // A planar robot's frame is its range-bearing scan: no camera frame to score against.
        static const slam::Frame kNoCameraFrame;
        if (!input && est.classifies()) throw std::logic_error("run loop: a frame without camera measurements");
        if (!input) input = &kNoCameraFrame;
        if (const auto c = scorer.scoreFrame(est, *input, index, &m, &trace)) r.estimate.push_back(*c);
      }
    }
    if (options.watch_feature >= 0) {
      scorer.finishTrace(source.measurements(), &trace);
      r.watched.push_back(trace);
    }
    r.frames.push_back(m);
    if (options.progress) options.progress(index + 1, total);
    if (source.done()) break;
    events = &source.next();
  }

  r.innovation_health = est.health().innovation;
  r.feature_init = est.frameReport().init;
  if (setup.association)
    if (const slam::AssociationCounts c = setup.association(); c.valid) r.association = c;
  if (r.classified) r.classification = scorer.classifications(est);
  if (r.camera_estimated && !est.health().diverged) {
    for (const slam::LandmarkEstimate& l : est.landmarks()) {
      r.final_landmarks.push_back(l);
      slam::Vec6 y;
      int object = -1;
      if (!source.feature(l.id, &y, &object)) y.setConstant(NAN);  // an image track without truth
      r.final_landmark_truth.push_back(y.head<3>());
      r.final_landmark_object.push_back(object);
      r.final_landmark_speed.push_back(y.tail<3>().norm());
    }
  }
  // Local maps: the global map at the end, scored.
  if (setup.local_maps && !est.health().diverged) r.local_maps = scoreLocalMaps(*setup.local_maps, source, r.frames, r.truth);
  const slam::Estimator& core = setup.image_stage ? setup.image_stage->inner() : est;
  // The filter's own time: in image mode `est` is the image stage, whose front end is timed
  // apart (frontend_seconds), and the filter behind it keeps its own clock.
  r.seconds = core.seconds();
  if (image) {
    for (const auto& [id, t] : image->tracks()) r.image_tracks.push_back({id, t});
    r.render_seconds = image->renderSeconds();
    r.frontend_seconds = setup.image_stage->frontEndSeconds();
    for (const int id : ever_mapped) {
      const ImageTrackTruth* t = image->track(id);
      ++r.image_ever_mapped;
      r.image_ever_mapped_moving += t && t->known && t->object >= 0 ? 1 : 0;
    }
    if (r.mask) {
      const std::set<int>& masked = setup.image_stage->maskedIds();
      for (const auto& [id, t] : image->tracks()) {
        if (!t.known) continue;
        const bool called = masked.count(id) > 0, moving = t.object >= 0;
        (called ? (moving ? r.mask->track_tp : r.mask->track_fp) : (moving ? r.mask->track_fn : r.mask->track_tn)) += 1;
      }
      r.mask->held_mapped = setup.image_stage->maskCounts().held_mapped;
      r.mask->withheld_new = setup.image_stage->maskCounts().withheld_new;
    }
  }
  return r;
}

}  // namespace sim
