#include "sim/estimation_run.hpp"

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <functional>
#include <memory>
#include <stdexcept>

#include "sim/eval/alignment.hpp"
#include "sim/eval/metrics.hpp"
#include "sim/eval/trajectory.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"
#include "sim/simulate_output.hpp"
#include "sim/simulation.hpp"
#include "slam/geometry/plane_warp.hpp"
#include "slam/geometry/quaternion.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/util/rng.hpp"

namespace sim {

namespace {

Eigen::Vector3d normal3(slam::Rng& rng) { return Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()); }

// The filter's prior, drawn around the truth so that the truth is a sample of it.
slam::MonoSlam::InitialCamera initialCamera(const EstimatorConfig& e, const CameraState& truth, slam::Rng& rng) {
  slam::MonoSlam::InitialCamera ic;
  ic.t0 = truth.t;
  ic.sigma_position = e.init_sigma_position;
  ic.sigma_orientation = e.init_sigma_orientation;
  ic.sigma_velocity = e.init_sigma_velocity;
  ic.sigma_angular_velocity = e.init_sigma_angular_velocity;
  // Truth = estimate (+) delta with delta ~ N(0, P0): estimate = truth (+) (-delta) to first order.
  slam::Vec6 d;
  d.head<3>() = e.init_sigma_position * normal3(rng);
  d.tail<3>() = e.init_sigma_orientation * normal3(rng);
  ic.T_wc = slam::posePlus(truth.T_wc, -d);
  ic.v_w = truth.v_w + e.init_sigma_velocity * normal3(rng);
  ic.omega_c = truth.omega_c + e.init_sigma_angular_velocity * normal3(rng);
  return ic;
}

// True [p_w ; v_w] of feature id now and its moving object (-1 static); false if unknown.
using TruthFn = std::function<bool(int id, slam::Vec6* y, int* object)>;

void scoreFrame(const slam::MonoSlam& filter, const TruthFn& truth, const SimFrame& f, FrameMetrics* m) {
  const slam::CameraEstimate c = filter.camera();
  const PoseNees pn = poseNees(f.camera.T_wc, c.T_wc, c.P_pose);
  m->nees_pose = pn.pose;
  m->nees_position = pn.position;
  m->nees_orientation = pn.orientation;
  m->error_position = (f.camera.T_wc.t - c.T_wc.t).norm();
  m->error_orientation = slam::so3Log(c.T_wc.R.transpose() * f.camera.T_wc.R).norm();
  m->sd_position = std::sqrt(c.P_pose.topLeftCorner<3, 3>().trace());
  m->sd_orientation = std::sqrt(c.P_pose.bottomRightCorner<3, 3>().trace());
  const slam::FrameReport& rep = filter.report();
  m->nis = rep.nis_dof > 0 ? rep.nis : NAN;
  m->nis_dof = rep.nis_dof;
  m->predicted_visible = rep.predicted_visible;
  m->measured = rep.measured;
  m->matched = rep.matched;
  m->gated = rep.gated;
  m->landmarks = rep.landmarks;
  m->added = rep.added;
  m->deleted = rep.deleted;
  m->switched = rep.switched;
  // Converged static features (not the known target) against their true positions.
  double se = 0.0;
  for (const slam::LandmarkEstimate& l : filter.landmarks()) {
    slam::Vec6 y;
    int object = -1;
    if (l.known || !l.converged || !truth(l.id, &y, &object) || object >= 0) continue;
    const Eigen::Vector3d e = y.head<3>() - l.p_w;
    bool ok = false;
    const double v = nees(e, l.P_p, &ok);
    if (!ok) continue;
    m->landmark_nees_sum += v;
    ++m->landmarks_scored;
    se += e.squaredNorm();
  }
  if (m->landmarks_scored > 0) m->landmark_error_rms = std::sqrt(se / m->landmarks_scored);
}

}  // namespace

bool featureTruth(const World& world, int id, slam::Vec6* y) {
  const auto& statics = world.staticPoints();
  if (id < 0) return false;
  if (id < static_cast<int>(statics.size())) {
    y->head<3>() = statics[static_cast<std::size_t>(id)].p_w;
    y->tail<3>().setZero();
    return true;
  }
  const std::size_t k = static_cast<std::size_t>(id) - statics.size();
  if (k >= world.objectFeatures().size()) return false;
  const ObjectFeature& of = world.objectFeatures()[k];
  const ObjectState& o = world.objects()[static_cast<std::size_t>(of.object)];
  const Eigen::Vector3d p = world.featurePosition(of);
  // Planar rigid motion: v = v_centre + yaw_rate e_z x (p - centre).
  const Eigen::Vector3d r(p.x() - o.p_w.x(), p.y() - o.p_w.y(), 0.0);
  y->head<3>() = p;
  y->tail<3>() = Eigen::Vector3d(o.v_w.x(), o.v_w.y(), 0.0) + o.yaw_rate * Eigen::Vector3d::UnitZ().cross(r);
  return true;
}

namespace {

// The measurements of a frame split by the truth labels: static and moving features.
void splitByLabel(const SimFrame& f, slam::Frame* statics, slam::Frame* moving) {
  statics->index = moving->index = f.measurements.index;
  statics->t = moving->t = f.measurements.t;
  statics->features.clear();
  moving->features.clear();
  for (std::size_t i = 0; i < f.measurements.features.size(); ++i)
    (f.truth.measurements[i].moving ? moving : statics)->features.push_back(f.measurements.features[i]);
}

// True speed of feature id now, and its object (-1 for a static point).
double featureSpeed(const TruthFn& truth, int id, int* object) {
  slam::Vec6 y;
  *object = -1;
  if (!truth(id, &y, object)) return 0.0;
  return y.tail<3>().norm();
}

// The trackers' world estimates against the truth: NEES (6 dof), errors, the watched trace.
void scoreTrackers(const slam::TrackerBank& bank, const slam::SE3& pose, const slam::Mat6* P_pose, const TruthFn& truth,
                   int watch_feature, TrackerTrace* trace, FrameMetrics* m) {
  const slam::TrackerBankReport& rep = bank.report();
  m->trackers = rep.trackers;
  m->tracker_created = rep.created;
  m->tracker_deleted = rep.deleted;
  m->tracker_updated = rep.updated;
  m->tracker_gated = rep.gated;
  double sp = 0.0, sv = 0.0;
  for (const slam::TrackerEstimate& e : bank.estimates(pose, P_pose)) {
    slam::Vec6 y;
    const bool watched = e.id == watch_feature;
    if (watched) trace->tracked = true, trace->x = e.x, trace->finite = e.finite, trace->y = e.y, trace->P = e.P;
    int object = -1;
    if (!e.finite || !truth(e.id, &y, &object)) continue;
    const slam::Vec6 err = y - e.y;
    bool ok = false;
    const double v = nees(err, e.P, &ok);
    if (watched) trace->truth = y, trace->nees = ok ? v : NAN;
    if (!ok) continue;
    m->tracker_nees_sum += v;
    ++m->trackers_scored;
    sp += err.head<3>().squaredNorm();
    sv += err.tail<3>().squaredNorm();
  }
  if (m->trackers_scored > 0) {
    m->tracker_error_position_rms = std::sqrt(sp / m->trackers_scored);
    m->tracker_error_velocity_rms = std::sqrt(sv / m->trackers_scored);
  }
}

// Prior means of new trackers drawn around the truth (w along the optical axis, v in the
// camera frame), so that the truth is a sample of the tracker's prior (`truth_sampled`).
slam::TrackerBank::PriorMeans truthSampledPriors(const TruthFn& truth, slam::Rng& rng, const slam::BotOptions& b) {
  return [truth, &rng, b](int id, const slam::SE3& T_wc, double* w, Eigen::Vector3d* v) {
    slam::Vec6 y;
    int object = -1;
    if (!truth(id, &y, &object)) return false;
    const Eigen::Vector3d p_c = T_wc.R.transpose() * (y.head<3>() - T_wc.t);
    if (!(p_c.z() > 0.0)) return false;
    *w = 1.0 / p_c.z() + b.inverse_depth_sigma * rng.normal();
    *v = T_wc.R.transpose() * y.tail<3>() + b.sigma_velocity * normal3(rng);
    return true;
  };
}

}  // namespace

RunResult runEstimator(const Scenario& scenario, const RunOptions& options) {
  RunResult r;
  r.run = options.run;
  const EstimatorConfig& est = scenario.estimator;
  using Type = EstimatorConfig::Type;
  const bool slam_on = est.type != Type::Bot;
  const bool trackers_on = est.trackers.enabled;
  const bool classify = est.type == Type::MonoSlamBot;
  const bool known_camera = est.trackers.ego_motion == TrackerConfig::EgoMotion::KnownCamera;
  r.camera_estimated = slam_on;
  r.gauge_fixed = slam_on && !scenario.world.target.points.empty();
  r.classified = classify;
  Simulation sim(scenario, options.run);
  slam::Rng init_rng(scenario.seed, options.run, "filter_init");
  slam::Rng tracker_rng(scenario.seed, options.run, "tracker_init");
  const int total = sim.frameCount();
  r.frames.reserve(static_cast<std::size_t>(total));

  std::unique_ptr<ImageSensor> image;
  if (scenario.sensor.type == SensorConfig::Type::Image) {
    if (!slam_on) throw std::invalid_argument("sensor type 'image' needs an estimator with SLAM, not 'bot'");
    image = std::make_unique<ImageSensor>(scenario, sim.world());
    r.image = true;
  }
  const World& world = sim.world();
  const TruthFn truth = [&world, &image](int id, slam::Vec6* y, int* object) {
    *object = -1;
    if (image && id >= kImageFeatureIdBase) return image->featureState(world, id, y, object);
    if (!featureTruth(world, id, y)) return false;
    const std::size_t n = world.staticPoints().size();
    if (id >= static_cast<int>(n)) *object = world.objectFeatures()[static_cast<std::size_t>(id) - n].object;
    return true;
  };
  const int targets = world.targetCount();

  const SimFrame& first = sim.step();
  // SLAM runs as MonoSLAMBOT: with the classifier (`monoslambot`), with the truth labels
  // (`oracle`, `monoslam` with trackers) or with every feature static (plain `monoslam`).
  std::unique_ptr<slam::MonoSlamBot> filter;
  if (slam_on) {
    slam::MonoSlamBotOptions mo;
    mo.slam = est.monoslam;
    mo.classifier = est.classifier.options;
    mo.trackers = est.trackers.bank;
    mo.retest_inconsistent = est.classifier.retest;
    mo.correlated_rays = classify && !known_camera && est.classifier.correlated;
    mo.keyframe_baseline = est.classifier.keyframe_baseline;
    mo.max_keyframes = est.classifier.max_keyframes;
    filter = std::make_unique<slam::MonoSlamBot>(scenario.camera.intrinsics, mo, initialCamera(est, first.camera, init_rng));
    const double ts = scenario.world.target.sigma;
    for (int i = 0; i < sim.world().targetCount(); ++i) {
      const Eigen::Vector3d p = sim.world().staticPoints()[static_cast<std::size_t>(i)].p_w + ts * normal3(init_rng);
      filter->addKnownLandmark(i, p, Eigen::Matrix3d::Identity() * ts * ts);
    }
    if (!classify) {
      filter->setOracle([truth, trackers_on](int id) {
        int object = -1;
        return trackers_on && featureSpeed(truth, id, &object) > kMovingSpeed;
      });
    }
    if (trackers_on && est.trackers.init == TrackerConfig::Init::TruthSampled)
      filter->trackers().setPriorMeans(truthSampledPriors(truth, tracker_rng, est.trackers.bank.bot));
  }
  std::unique_ptr<slam::TrackerBank> bank;  // estimator type `bot`: trackers on the known camera
  if (!slam_on) {
    bank = std::make_unique<slam::TrackerBank>(scenario.camera.intrinsics, est.trackers.bank);
    if (est.trackers.init == TrackerConfig::Init::TruthSampled)
      bank->setPriorMeans(truthSampledPriors(truth, tracker_rng, est.trackers.bank.bot));
  }

  // Truth of each classification over its window: (id, attempt) -> feature.
  std::map<std::pair<int, int>, ClassifiedFeature> decided;
  slam::Frame statics, moving, image_in;
  std::vector<slam::MeasurementPrediction> predictions;
  std::vector<std::pair<int, Eigen::Vector2d>> fallback;
  std::map<int, Eigen::Matrix2d> warps;
  std::map<int, std::pair<slam::SE3, Eigen::Vector2d>> detected_from;  // image id -> (camera estimate, pixel)
  slam::SE3 last_pose;
  double last_t = first.t;
  using Clock = std::chrono::steady_clock;
  auto process = [&](const SimFrame& f) {
    FrameMetrics m;
    m.frame = f.index;
    m.t = f.t;
    r.truth.push_back(f.camera.T_wc);
    TrackerTrace trace;
    trace.frame = f.index;
    trace.t = f.t;
    if (slam_on && !filter->diverged()) {
      const slam::Frame* input = &f.measurements;
      if (image) {
        // Active search: the map's predicted regions; every other track is looked for around
        // its last pixel turned by the predicted camera rotation (points at infinity).
        auto t0 = Clock::now();
        const slam::Mat3 R_before = filter->slam().camera().T_wc.R;
        predictions = filter->predict(f.t, scenario.sensor.pixel_sigma);
        const slam::Mat3 R_turn = filter->slam().camera().T_wc.R.transpose() * R_before;
        r.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
        fallback.clear();
        for (const auto& [id, uv] : image->liveTracks()) {
          const slam::Vec3 d = R_turn * slam::backProject(scenario.camera.intrinsics, uv);
          if (d.z() > 1e-6) fallback.emplace_back(id, slam::project(scenario.camera.intrinsics, d));
        }
        // Template warps (MonoSLAM's): each map feature's patch taken as a plane through its
        // estimated point facing the camera it was detected from, carried to the predicted view.
        warps.clear();
        if (scenario.sensor.frontend.warp_template && !predictions.empty()) {
          const slam::SE3 T_pred = filter->slam().camera().T_wc;
          for (const slam::LandmarkEstimate& l : filter->slam().landmarks()) {
            const auto fp = detected_from.find(l.id);
            if (!l.euclidean || fp == detected_from.end()) continue;
            const slam::Vec3 n = fp->second.first.t - l.p_w;
            if (!(n.norm() > 1e-6)) continue;
            warps[l.id] = slam::planeInducedAffine(scenario.camera.intrinsics, fp->second.first, T_pred, l.p_w, n,
                                                   fp->second.second);
          }
        }
        const slam::Frame tracked =
            image->measure(world, f.index, f.t, f.camera.T_wc, predictions, fallback, warps);
        image_in.index = f.index;
        image_in.t = f.t;
        image_in.features.clear();
        for (const slam::FeatureMeasurement& m : f.measurements.features)  // the known target, a fiducial
          if (m.id < targets) image_in.features.push_back(m);
        image_in.features.insert(image_in.features.end(), tracked.features.begin(), tracked.features.end());
        for (const ImageMeasurementTruth& mt : image->truth()) r.image_measurements.push_back({f.index, mt});
        input = &image_in;
      }
      const auto t0 = Clock::now();
      filter->process(*input, known_camera ? &f.camera.T_wc : nullptr);
      r.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      if (image) {
        // Where each new track was detected from: the camera estimate of its first frame.
        if (!filter->diverged())
          for (const ImageMeasurementTruth& mt : image->truth())
            if (mt.detection) detected_from[mt.id] = {filter->slam().camera().T_wc, mt.uv};
        // The front end stops following what the estimator has no more use for.
        for (const auto& [id, uv] : image->liveTracks())
          if (filter->discarded(id)) image->drop(id);
        if (options.on_image_frame) {
          ImageFrameView v;
          v.frame = f.index;
          v.t = f.t;
          v.image = &image->image();
          v.T_wc = &f.camera.T_wc;
          v.measurements = &image_in;
          v.predictions = &predictions;
          v.truth = &image->truth();
          v.filter = filter.get();
          v.targets = targets;
          options.on_image_frame(v);
        }
      }
      if (filter->diverged()) {
        r.diverged = true;
        r.diverged_frame = f.index;
        r.divergence = filter->slam().divergence();
      } else {
        scoreFrame(filter->slam(), truth, f, &m);
        r.estimate.push_back(filter->slam().camera());
        if (trackers_on) {
          const slam::Mat6 P = filter->trackerPoseCovariance();
          scoreTrackers(filter->trackers(), filter->trackerPose(), known_camera ? nullptr : &P, truth,
                        options.watch_feature, &trace, &m);
          trace.ego = filter->lastEgoMotion();
        }
        const slam::MonoSlamBotReport& br = filter->report();
        m.candidates = br.candidates;
        m.decided_static = br.decided_static;
        m.decided_moving = br.decided_moving;
        m.given_up = br.given_up;
        m.retested = br.retested + br.to_trackers;
        if (classify) {
          // Truth of a classification: moving if the feature moved at any frame it was
          // observed in while being classified (its top speed over the window).
          for (const slam::FeatureMeasurement& fm : input->features) {
            const slam::ClassificationRecord* rec = filter->classifier().record(fm.id);
            if (!rec || !(rec->pending() || rec->decision_frame == f.index)) continue;
            ClassifiedFeature& cf = decided[{rec->id, rec->attempt}];
            int object = -1;
            cf.truth_speed = std::max(cf.truth_speed, featureSpeed(truth, fm.id, &object));
            cf.object = object;
            cf.truth_moving = cf.truth_speed > kMovingSpeed;
          }
        }
      }
    }
    if (!slam_on) {
      splitByLabel(f, &statics, &moving);
      const auto t0 = Clock::now();
      if (f.index > 0) {
        const slam::EgoMotion ego = slam::egoMotionBetween(last_pose, f.camera.T_wc, f.t - last_t);
        bank->predict(ego);
        trace.ego = ego;
      }
      bank->update(moving, f.camera.T_wc);
      r.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
      scoreTrackers(*bank, f.camera.T_wc, nullptr, truth, options.watch_feature, &trace, &m);
      last_pose = f.camera.T_wc;
      last_t = f.t;
    }
    if (options.watch_feature >= 0) {
      for (const auto& fm : f.measurements.features)
        if (fm.id == options.watch_feature) trace.measured = true;
      if (!trace.tracked || !trace.finite) featureTruth(sim.world(), options.watch_feature, &trace.truth);
      r.watched.push_back(trace);
    }
    r.frames.push_back(m);
    if (options.progress) options.progress(f.index + 1, total);
  };
  process(first);
  while (!sim.done()) process(sim.step());

  if (classify) {
    // Every record with the truth over its window (a record never observed after a re-test
    // gets the truth at the end of the run).
    for (const slam::ClassificationRecord& rec : filter->classifier().records()) {
      const auto it = decided.find({rec.id, rec.attempt});
      ClassifiedFeature cf;
      if (it != decided.end()) {
        cf = it->second;
      } else {
        cf.truth_speed = featureSpeed(truth, rec.id, &cf.object);
        cf.truth_moving = cf.truth_speed > kMovingSpeed;
      }
      cf.rec = rec;
      r.classification.push_back(cf);
    }
  }
  if (slam_on && !filter->diverged()) {
    for (const slam::LandmarkEstimate& l : filter->slam().landmarks()) {
      r.final_landmarks.push_back(l);
      slam::Vec6 y;
      int object = -1;
      if (!truth(l.id, &y, &object)) y.setConstant(NAN);  // an image track without truth
      r.final_landmark_truth.push_back(y.head<3>());
      r.final_landmark_object.push_back(object);
      r.final_landmark_speed.push_back(y.tail<3>().norm());
    }
  }
  if (image) {
    for (const auto& [id, t] : image->tracks()) r.image_tracks.push_back({id, t});
    r.render_seconds = image->renderSeconds();
    r.frontend_seconds = image->frontEndSeconds();
  }
  return r;
}

namespace {

nlohmann::json statsJson(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const eval::ErrorStatistics s = eval::computeStatistics(v);
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"max", s.max}, {"n", s.n}};
}

}  // namespace

nlohmann::json runSummary(const Scenario& scenario, const RunResult& r) {
  nlohmann::json j;
  j["scenario"] = scenario.name;
  j["scenario_hash"] = scenarioHash(scenario);
  j["seed"] = scenario.seed;
  j["run"] = r.run;
  j["version"] = versionString();
  j["estimator"] = estimatorTypeName(scenario.estimator.type);
  if (scenario.estimator.trackers.enabled)
    j["trackers"] = {{"ego_motion", scenario.estimator.trackers.ego_motion == TrackerConfig::EgoMotion::KnownCamera
                                        ? "known_camera" : "slam_camera"},
                     {"init", scenario.estimator.trackers.init == TrackerConfig::Init::TruthSampled ? "truth_sampled" : "prior"}};
  j["landmark"] = slam::landmarkKindName(scenario.estimator.monoslam.landmark);
  j["frames"] = r.frames.size();
  j["frames_estimated"] = r.estimate.size();
  j["diverged"] = r.diverged;
  if (r.diverged) {
    j["diverged_frame"] = r.diverged_frame;
    j["divergence"] = r.divergence;
  }
  if (!r.camera_estimated)
    j["gauge"] = "known camera: trackers in the true world frame, absolute NEES meaningful";
  else
    j["gauge"] = r.gauge_fixed ? "known target: frame and scale fixed, absolute NEES meaningful"
                               : "no known target: absolute NEES depends on the gauge; use the Sim(3)-aligned errors";
  // Averages over the estimated frames.
  double sp = 0, spos = 0, srot = 0, snis = 0;
  long n = 0, nnis = 0, nis_dof = 0;
  long lm_count = 0;
  double lm_sum = 0;
  std::vector<double> epos, erot;
  for (const FrameMetrics& m : r.frames) {
    if (!std::isfinite(m.nees_pose)) continue;
    sp += m.nees_pose;
    spos += m.nees_position;
    srot += m.nees_orientation;
    ++n;
    if (m.nis_dof > 0) snis += m.nis, nis_dof += m.nis_dof, ++nnis;
    lm_sum += m.landmark_nees_sum;
    lm_count += m.landmarks_scored;
    epos.push_back(m.error_position);
    erot.push_back(m.error_orientation);
  }
  j["mean_nees"] = {{"pose", n ? nanToNull(sp / n) : nullptr},
                    {"position", n ? nanToNull(spos / n) : nullptr},
                    {"orientation", n ? nanToNull(srot / n) : nullptr},
                    {"landmark", lm_count ? nanToNull(lm_sum / lm_count) : nullptr},
                    {"landmark_values", lm_count}};
  j["nis"] = {{"sum", snis}, {"dof", nis_dof}, {"per_dof", nis_dof ? nanToNull(snis / nis_dof) : nullptr}};
  {
    long long tn = 0;
    double ts = 0.0, tse_p = 0.0, tse_v = 0.0;
    for (const FrameMetrics& m : r.frames) {
      if (m.trackers_scored == 0) continue;
      tn += m.trackers_scored;
      ts += m.tracker_nees_sum;
      tse_p += m.tracker_error_position_rms * m.tracker_error_position_rms * m.trackers_scored;
      tse_v += m.tracker_error_velocity_rms * m.tracker_error_velocity_rms * m.trackers_scored;
    }
    j["mean_nees"]["tracker"] = tn ? nanToNull(ts / static_cast<double>(tn)) : nullptr;
    j["mean_nees"]["tracker_values"] = tn;
    j["tracker_rmse"] = {{"position_m", tn ? nanToNull(std::sqrt(tse_p / tn)) : nullptr},
                         {"velocity_mps", tn ? nanToNull(std::sqrt(tse_v / tn)) : nullptr}};
  }
  j["error"] = {{"position_m", statsJson(epos)}, {"orientation_rad", statsJson(erot)}};
  // Sim(3)-aligned position error over the estimated frames (the gauge-free figure).
  if (r.estimate.size() >= 3) {
    Eigen::Matrix3Xd est(3, r.estimate.size()), ref(3, r.estimate.size());
    for (std::size_t i = 0; i < r.estimate.size(); ++i) est.col(i) = r.estimate[i].T_wc.t, ref.col(i) = r.truth[i].t;
    if (const auto S = eval::umeyamaAlignment(est, ref, true)) {
      Eigen::Matrix3Xd aligned(3, est.cols());
      for (Eigen::Index i = 0; i < est.cols(); ++i) aligned.col(i) = (*S)(est.col(i));
      j["sim3_aligned"] = {{"scale", S->scale}, {"position_m", statsJson(eval::apeTranslation(ref, aligned))}};
    }
  }
  int mapped = 0, converged = 0, moving = 0;
  for (std::size_t i = 0; i < r.final_landmarks.size(); ++i) {
    ++mapped;
    converged += r.final_landmarks[i].converged ? 1 : 0;
    moving += r.final_landmark_object[i] >= 0 ? 1 : 0;
  }
  j["final_map"] = {{"landmarks", mapped}, {"converged", converged}, {"on_moving_objects", moving}};
  j["sensor"] = scenario.sensor.type == SensorConfig::Type::Image ? "image" : "projection";
  if (r.image) {
    ImageTrackingStats st;
    st.add(r.image_measurements, r.image_tracks, scenario.sensor.pixel_sigma);
    j["image"] = st.json(scenario.sensor.pixel_sigma);
    const slam::FrontEndOptions& fo = scenario.sensor.frontend;
    j["image"]["frontend"] = {{"method", fo.method == slam::SearchMethod::kKlt ? "klt" : "active"},
                              {"max_features", fo.max_features}};
  }
  if (r.classified) {
    const slam::ClassifierOptions& co = scenario.estimator.classifier.options;
    j["classification"] = {
        {"method", co.method == slam::ClassifierOptions::Method::Epipolar ? "epipolar" : "ray_bundle"},
        {"alpha", co.alpha},
        {"first", classificationJson(countClassifications(r.classification, ClassificationView::First), co.alpha)},
        {"final", classificationJson(countClassifications(r.classification, ClassificationView::Final), co.alpha)},
        {"all", classificationJson(countClassifications(r.classification, ClassificationView::All), co.alpha)}};
  }
  return j;
}

const std::vector<std::string>& metricsColumns() {
  static const std::vector<std::string> c = {
      "frame", "t", "nees_pose", "nees_position", "nees_orientation", "nis", "nis_dof", "error_position",
      "error_orientation", "sd_position", "sd_orientation", "predicted_visible", "measured", "matched", "gated",
      "landmarks", "added", "deleted", "switched", "landmarks_scored", "landmark_nees_sum", "landmark_error_rms",
      "trackers", "tracker_created", "tracker_deleted", "tracker_updated", "tracker_gated", "trackers_scored",
      "tracker_nees_sum", "tracker_error_position_rms", "tracker_error_velocity_rms", "candidates",
      "decided_static", "decided_moving", "given_up", "retested"};
  return c;
}

void writeRunDirectory(const Scenario& scenario, const RunResult& r, const std::string& dir, bool overwrite) {
  StagedDirectory out(dir, overwrite);
  {
    TextFile f(out.file("truth_cam.tum"));
    f.printf("# t tx ty tz qx qy qz qw  (true T_wc, camera to world)\n");
    for (std::size_t i = 0; i < r.truth.size(); ++i) f.printf("%s", eval::tumLine(r.frames[i].t, r.truth[i]).c_str());
    f.close();
  }
  {
    TextFile f(out.file("est_cam.tum"));
    TextFile c(out.file("est_cam_cov.txt"));
    f.printf("# t tx ty tz qx qy qz qw  (estimated T_wc, camera to world)\n");
    c.printf(
                 "# t and the 21 upper-triangle entries (row by row) of the 6x6 pose covariance in the NEES\n"
                 "# convention [dp ; dtheta]: p_true = p_est + dp, R_true = R_est Exp(dtheta) (docs/geometry.md)\n");
    for (const slam::CameraEstimate& e : r.estimate) {
      f.printf("%s", eval::tumLine(e.t, e.T_wc).c_str());
      c.printf("%.9f", e.t);
      for (int i = 0; i < 6; ++i)
        for (int j = i; j < 6; ++j) c.printf(" %.17g", e.P_pose(i, j));
      c.printf("\n");
    }
    f.close();
    c.close();
  }
  {
    TextFile f(out.file("metrics.csv"));
    const auto& cols = metricsColumns();
    for (std::size_t i = 0; i < cols.size(); ++i) f.printf("%s%s", i ? "," : "", cols[i].c_str());
    f.printf("\n");
    for (const FrameMetrics& m : r.frames)
      f.printf("%d,%.9f,%.17g,%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g,%.17g,%d,%d,%d,%d,%d,%d,%d,%d,%d,%.17g,%.17g,"
               "%d,%d,%d,%d,%d,%d,%.17g,%.17g,%.17g,%d,%d,%d,%d,%d\n",
               m.frame, m.t, m.nees_pose, m.nees_position, m.nees_orientation, m.nis, m.nis_dof,
               m.error_position, m.error_orientation, m.sd_position, m.sd_orientation, m.predicted_visible,
               m.measured, m.matched, m.gated, m.landmarks, m.added, m.deleted, m.switched, m.landmarks_scored,
               m.landmark_nees_sum, m.landmark_error_rms, m.trackers, m.tracker_created, m.tracker_deleted,
               m.tracker_updated, m.tracker_gated, m.trackers_scored, m.tracker_nees_sum,
               m.tracker_error_position_rms, m.tracker_error_velocity_rms, m.candidates, m.decided_static,
               m.decided_moving, m.given_up, m.retested);
    f.close();
  }
  {
    TextFile f(out.file("landmarks.csv"));
    f.printf(
                 "id,kind,known,object,euclidean,converged,x,y,z,cov_xx,cov_xy,cov_xz,cov_yy,cov_yz,cov_zz,"
                 "true_x,true_y,true_z,first_frame\n");
    for (std::size_t i = 0; i < r.final_landmarks.size(); ++i) {
      const slam::LandmarkEstimate& l = r.final_landmarks[i];
      const Eigen::Vector3d& t = r.final_landmark_truth[i];
      f.printf("%d,%s,%d,%d,%d,%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d\n",
                   l.id, slam::landmarkKindName(l.kind).c_str(), l.known ? 1 : 0, r.final_landmark_object[i],
                   l.euclidean ? 1 : 0, l.converged ? 1 : 0, l.p_w.x(), l.p_w.y(), l.p_w.z(), l.P_p(0, 0),
                   l.P_p(0, 1), l.P_p(0, 2), l.P_p(1, 1), l.P_p(1, 2), l.P_p(2, 2), t.x(), t.y(), t.z(),
                   l.first_frame);
    }
    f.close();
  }
  if (r.classified) {
    TextFile f(out.file("classification.csv"));
    const auto& cols = classificationColumns();
    for (std::size_t i = 0; i < cols.size(); ++i) f.printf("%s%s", i ? "," : "", cols[i].c_str());
    f.printf("\n");
    for (const ClassifiedFeature& c : r.classification) f.printf("%s\n", classificationRow(c).c_str());
    f.close();
  }
  if (r.image) {
    writeFileAtomic(out.file("image_measurements.csv"), imageMeasurementsCsv(r.image_measurements));
    writeFileAtomic(out.file("image_tracks.csv"), imageTracksCsv(r.image_tracks));
  }
  writeFileAtomic(out.file("summary.json"), runSummary(scenario, r).dump(2) + "\n");
  const double per_frame = r.estimate.empty() ? 0.0 : r.seconds / static_cast<double>(r.estimate.size());
  writeFileAtomic(out.file("timing.json"),
                  nlohmann::json({{"filter_seconds", r.seconds},
                                  {"ms_per_frame", 1e3 * per_frame},
                                  {"render_seconds", r.render_seconds},
                                  {"frontend_seconds", r.frontend_seconds}})
                          .dump(2) + "\n");
  out.commit();
}

}  // namespace sim
