#include "sim/estimation_run.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "sim/estimator_factory.hpp"
#include "sim/local_maps_output.hpp"
#include "sim/eval/alignment.hpp"
#include "sim/eval/metrics.hpp"
#include "sim/eval/trajectory.hpp"
#include "sim/file_digest.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"
#include "sim/simulate_output.hpp"
#include "sim/truth/feature_ids.hpp"
#include "slam/geometry/so3.hpp"

namespace sim {

bool featureTruth(const World& world, int id, slam::Vec6* y) {
  const FeatureIdLayout ids = featureIdsOf(world);
  switch (ids.kind(id)) {
    case FeatureIdLayout::Kind::Target:
    case FeatureIdLayout::Kind::Static:
      y->head<3>() = world.staticPoints()[static_cast<std::size_t>(id)].p_w;
      y->tail<3>().setZero();
      return true;
    case FeatureIdLayout::Kind::ObjectFeature: {
      const ObjectFeature& of = world.objectFeatures()[static_cast<std::size_t>(ids.index(id))];
      const ObjectState& o = world.objects()[static_cast<std::size_t>(of.object)];
      const Eigen::Vector3d p = world.featurePosition(of);
      // Planar rigid motion: v = v_centre + yaw_rate e_z x (p - centre).
      const Eigen::Vector3d r(p.x() - o.p_w.x(), p.y() - o.p_w.y(), 0.0);
      y->head<3>() = p;
      y->tail<3>() = Eigen::Vector3d(o.v_w.x(), o.v_w.y(), 0.0) + o.yaw_rate * Eigen::Vector3d::UnitZ().cross(r);
      return true;
    }
    default:
      return false;
  }
}

namespace {

nlohmann::json statsJson(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  const eval::ErrorStatistics s = eval::computeStatistics(v);
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"max", s.max}, {"n", s.n}};
}

}  // namespace

namespace {

// A ratio, null when its denominator is 0.
nlohmann::json ratio(double num, double den) { return den > 0 ? nlohmann::json(num / den) : nlohmann::json(nullptr); }

nlohmann::json maskSummary(const SensorConfig& s, const MaskRunStats& m) {
  const char* cue = s.moving_cue == SensorConfig::MovingCue::Mask ? "mask"
                    : s.moving_cue == SensorConfig::MovingCue::Both ? "both" : "geometric (mask scored, not used)";
  const slam::detection::MovingObjectMaskOptions& o = s.moving_mask;
  const double tp = m.pixel_tp, fp = m.pixel_fp, fn = m.pixel_fn;
  const double ttp = m.track_tp, tfp = m.track_fp, tfn = m.track_fn;
  return {{"cue", cue},
          {"labelling", slam::detection::labellingName(o.labelling)},
          {"smoothness", o.mrf.smoothness},
          {"compensation", slam::detection::compensationName(o.compensation)},
          {"pose", s.mask_true_camera ? "true_camera" : "estimate"},
          {"new_reference_deg", o.new_reference_deg},
          {"new_reference_m", o.new_reference_m},
          {"dilate_px", o.dilate_px},
          {"min_area_px", o.min_area_px},
          {"blur_px", o.blur_px},
          {"frames", s.mask_frames},
          {"new_references", m.new_references},
          {"registration_rms_mean", ratio(m.registration_rms_sum, m.registration_frames)},
          {"pixels", {{"from_frame", s.mask_score_from_frame}, {"frames", m.frames_scored}, {"tp", m.pixel_tp},
                      {"fp", m.pixel_fp}, {"fn", m.pixel_fn}, {"precision", ratio(tp, tp + fp)},
                      {"recall", ratio(tp, tp + fn)}, {"f", ratio(2 * tp, 2 * tp + fp + fn)}}},
          {"tracks", {{"tp", m.track_tp}, {"fp", m.track_fp}, {"fn", m.track_fn}, {"tn", m.track_tn},
                      {"precision", ratio(ttp, ttp + tfp)}, {"recall", ratio(ttp, ttp + tfn)}}},
          {"held_mapped_measurements", m.held_mapped},
          {"withheld_tracks", m.withheld_new}};
}

}  // namespace

nlohmann::json runSummary(const Scenario& scenario, const RunResult& r) {
  nlohmann::json j;
  j["scenario"] = scenario.name;
  j["scenario_hash"] = scenarioHash(scenario);
  j["seed"] = scenario.seed;
  j["run"] = r.run;
  j["version"] = versionString();
  const EstimatorConfig est = resolveEstimatorConfig(scenario.estimator);
  j["estimator"] = r.estimator.empty() ? estimatorTypeName(scenario.estimator.type) : r.estimator;
  // Every use of the truth by the estimator (sim/estimator_factory.hpp): what a reader must
  // know to judge the figures.
  j["truth_hooks"] = r.truth_hooks;
  // Each sensor of the stream and how many of its events the estimator took: an IMU that the
  // estimator ignores shows here as used 0.
  j["sensors"] = nlohmann::json::array();
  for (const SensorUse& u : r.sensors)
    j["sensors"].push_back({{"id", u.id}, {"kind", slam::sensorKindName(u.kind)}, {"events", u.events}, {"used", u.used}});
  if (*est.trackers.enabled)
    j["trackers"] = {{"ego_motion", *est.trackers.ego_motion == TrackerConfig::EgoMotion::KnownCamera
                                        ? "known_camera" : "slam_camera"},
                     {"init", scenario.estimator.trackers.init == TrackerConfig::Init::TruthSampled ? "truth_sampled" : "prior"}};
  j["landmark"] = scenario.estimator.monoslam.particle_depth_init
                      ? std::string("particle_xyz")
                      : slam::landmarkKindName(scenario.estimator.monoslam.landmark);
  if (r.feature_init.valid) {
    // docs/output-formats.md: started, lost before a first EKF update, particle candidates
    // given up and converted, and the frames from first sight to the first update.
    const slam::FeatureInitCounts& c = r.feature_init;
    j["feature_init"] = {{"started", c.started},
                         {"lost_in_init", c.lost_in_init},
                         {"given_up", c.given_up},
                         {"converted", c.converted},
                         {"first_updates", c.first_updates},
                         {"first_update_frames_sum", c.first_update_frames},
                         {"mean_frames_to_first_update",
                          c.first_updates > 0 ? nlohmann::json(static_cast<double>(c.first_update_frames) / c.first_updates)
                                              : nlohmann::json(nullptr)}};
  }
  if (scenario.planar && scenario.planar->course == PlanarConfig::Course::BaileyLoop) {
    // Who drove the truth and how well it followed the course (docs/planar-slam.md sec. 15.7).
    const PlanarConfig& p = *scenario.planar;
    const CourseDrive& d = p.drive;
    nlohmann::json dj = {{"type", p.driver == PlanarConfig::Driver::PurePursuit ? "pure_pursuit" : "waypoints"},
                         {"duration_s", d.duration},
                         {"path_length_m", d.path_length},
                         {"distance_m", d.distance},
                         {"lap_time_s", d.lap_time >= 0.0 ? nlohmann::json(d.lap_time) : nlohmann::json(nullptr)},
                         {"cross_track_rms_m", d.cross_track_rms},
                         {"cross_track_max_m", d.cross_track_max}};
    if (p.driver == PlanarConfig::Driver::PurePursuit)
      dj["pursuit"] = {{"lookahead_m", p.pursuit.lookahead},
                       {"max_speed", p.pursuit.max_speed},
                       {"min_speed", p.pursuit.min_speed},
                       {"max_lateral_acc", p.pursuit.max_lateral_acc}};
    j["driver"] = dj;
  }
  if (r.planar_body) {
    // The robot as a Box2D body (docs/planar-slam.md, section 15.5): how often it touched
    // something, the moving objects of robot.objects included.
    j["robot_body"] = {{"collision_steps", r.planar_body->collision_steps},
                       {"object_collision_steps", r.planar_body->object_collision_steps},
                       {"objects", scenario.planar->objects.size()}};
  }
  if (r.association) {
    // Unknown data association of a planar EKF-SLAM run (docs/planar-slam.md, section 16),
    // counted against the returns' true ids.
    const slam::AssociationCounts& c = *r.association;
    const long pole_returns = c.returns - c.clutter;
    j["association"] = {
        {"method", slam::associationMethodName(scenario.estimator.association.method)},
        {"gate_probability", scenario.estimator.association.gate_probability},
        {"joint_probability", scenario.estimator.association.joint_probability},
        {"confirm_hits", scenario.estimator.association.confirm_hits},
        {"confirm_scans", scenario.estimator.association.confirm_scans},
        {"scans", c.scans},
        {"returns", c.returns},
        {"clutter", c.clutter},
        {"paired", c.paired},
        {"correct", c.correct},
        {"wrong", c.wrong},
        {"clutter_paired", c.clutter_paired},
        {"new_landmarks", c.new_landmarks},
        {"new_duplicates", c.new_duplicates},
        {"new_clutter", c.new_clutter},
        {"dropped", c.dropped},
        {"dropped_clutter", c.dropped_clutter},
        {"removed", c.removed},
        {"removed_clutter", c.removed_clutter},
        {"jcbb_nodes", c.nodes},
        {"jcbb_node_limited_scans", c.node_limited},
        // Mistakes: wrong pairings and clutter fused, over the pairings made.
        {"mistake_rate", c.paired > 0 ? nlohmann::json(static_cast<double>(c.wrong + c.clutter_paired) / c.paired)
                                      : nlohmann::json(nullptr)},
        // A pole's returns not fused into its own landmark (wrong, duplicate or dropped), over its
        // returns but the first ones, which start its landmark.
        {"missed_rate", pole_returns > 0 ? nlohmann::json(static_cast<double>(pole_returns - c.correct -
                                                                              (c.new_landmarks - c.new_duplicates - c.new_clutter)) /
                                                          std::max(1L, pole_returns - (c.new_landmarks - c.new_duplicates - c.new_clutter)))
                                         : nlohmann::json(nullptr)}};
  }
  j["frames"] = r.frames.size();
  j["frames_estimated"] = r.estimate.size();
  j["diverged"] = r.diverged;
  if (r.diverged) {
    j["diverged_frame"] = r.diverged_frame;
    j["divergence"] = r.divergence;
  }
  // The estimator's own verdict, without the truth (docs/consistency.md sec. 5): diverged (a
  // numerical failure: estimates end there), inconsistent (a windowed test of its innovations
  // failed: the run goes on and is scored), or ok.
  {
    const slam::InnovationHealthReport& n = r.innovation_health;
    nlohmann::json h;
    h["outcome"] = r.diverged ? "diverged" : n.inconsistent() ? "inconsistent" : "ok";
    h["frame"] = r.diverged ? nlohmann::json(r.diverged_frame)
                            : n.inconsistent() ? nlohmann::json(n.first_failed_frame) : nlohmann::json(nullptr);
    h["reason"] = r.diverged ? r.divergence : n.inconsistent() ? "innovation test: " + n.reason : std::string();
    if (n.enabled)
      h["innovation_test"] = {
          {"window", n.window},
          {"nis_alpha", n.alpha},
          {"max_gated_fraction", n.max_gated_fraction},
          {"windows_tested", n.windows_tested},
          {"windows_failed", n.windows_failed},
          {"first_failed_frame", n.inconsistent() ? nlohmann::json(n.first_failed_frame) : nlohmann::json(nullptr)},
          {"reason", n.reason}};
    else
      h["innovation_test"] = nullptr;
    j["health"] = h;
  }
  if (!r.camera_estimated)
    j["gauge"] = "known camera: trackers in the true world frame, absolute NEES meaningful";
  else if (!r.gauge.empty())
    j["gauge"] = r.gauge;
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
  // The dimension of each scored error (the mean NEES below and metrics.csv's NEES columns).
  j["nees_dof"] = r.planar ? nlohmann::json{{"pose", 3}, {"position", 2}, {"orientation", 1}, {"landmark", 2}}
                           : nlohmann::json{{"pose", 6}, {"position", 3}, {"orientation", 3}, {"landmark", 3}};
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
  // Sim(3)-aligned position error over the estimated frames (the gauge-free figure); where it
  // cannot be computed, the reason (a straight path leaves the rotation about it free).
  if (r.estimate.size() >= 3) {
    Eigen::Matrix3Xd est(3, r.estimate.size()), ref(3, r.estimate.size());
    for (std::size_t i = 0; i < r.estimate.size(); ++i) est.col(i) = r.estimate[i].T_wc.t, ref.col(i) = r.truth[i].t;
    if (const auto S = eval::umeyamaAlignment(est, ref, true)) {
      Eigen::Matrix3Xd aligned(3, est.cols());
      for (Eigen::Index i = 0; i < est.cols(); ++i) aligned.col(i) = (*S)(est.col(i));
      j["sim3_aligned"] = {{"scale", S->scale}, {"position_m", statsJson(eval::apeTranslation(ref, aligned))}};
    } else {
      j["sim3_aligned"] = {{"unavailable", "alignment degenerate: the " + std::to_string(r.estimate.size()) +
                                               " camera positions (estimated and true) are coincident or on a line"}};
    }
  } else if (r.camera_estimated) {
    j["sim3_aligned"] = {{"unavailable", "fewer than 3 estimated frames"}};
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
    if (fo.detector != slam::Detector::kShiTomasi)  // the default is not written, so older outputs stay as they were
      j["image"]["frontend"]["detector"] = fo.detector == slam::Detector::kFast ? "fast" : "orb";
    if (r.camera_estimated)
      j["image"]["ever_mapped"] = {{"tracks", r.image_ever_mapped}, {"on_moving_objects", r.image_ever_mapped_moving}};
  }
  if (r.mask) j["moving_mask"] = maskSummary(scenario.sensor, *r.mask);
  if (r.classified) {
    const slam::ClassifierOptions& co = scenario.estimator.monoslambot.classifier;
    j["classification"] = {
        {"method", co.method == slam::ClassifierOptions::Method::Epipolar ? "epipolar" : "ray_bundle"},
        {"alpha", co.alpha},
        {"first", classificationJson(countClassifications(r.classification, ClassificationView::First), co.alpha)},
        {"final", classificationJson(countClassifications(r.classification, ClassificationView::Final), co.alpha)},
        {"all", classificationJson(countClassifications(r.classification, ClassificationView::All), co.alpha)}};
  }
  if (r.local_maps) j["local_maps"] = localMapsSummary(*r.local_maps);
  return j;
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
    // The same estimate and truth in OpenVINS's ov_eval format (docs/output-formats.md). Its
    // NEES tool refuses a ground truth without covariance columns, so the truth carries zeros.
    TextFile f(out.file("est_cam_ov.txt"));
    TextFile g(out.file("truth_cam_ov.txt"));
    const char* header =
        "# timestamp(s) tx ty tz qx qy qz qw Pr11 Pr12 Pr13 Pr22 Pr23 Pr33 Pt11 Pt12 Pt13 Pt22 Pt23 Pt33\n";
    f.printf("%s", header);
    g.printf("%s", header);
    for (const slam::CameraEstimate& e : r.estimate) f.printf("%s", eval::ovEvalLine(e.t, e.T_wc, e.P_pose).c_str());
    for (std::size_t i = 0; i < r.truth.size(); ++i)
      g.printf("%s", eval::ovEvalLine(r.frames[i].t, r.truth[i], Eigen::Matrix<double, 6, 6>::Zero()).c_str());
    f.close();
    g.close();
  }
  {
    TextFile f(out.file("metrics.csv"));
    f.printf("%s", metricsHeader().c_str());
    for (const FrameMetrics& m : r.frames) f.printf("%s", metricsRow(m).c_str());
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
  if (r.trackers_recorded) {
    // One row per tracker and frame (docs/output-formats.md, trackers.csv): the world estimate,
    // its covariance as the 21 upper-triangle entries row by row, the truth and the NEES.
    TextFile f(out.file("trackers.csv"));
    f.printf("frame,t,id,object,finite,x,y,z,vx,vy,vz");
    static const char* kName[6] = {"x", "y", "z", "vx", "vy", "vz"};
    for (int i = 0; i < 6; ++i)
      for (int k = i; k < 6; ++k) f.printf(",cov_%s_%s", kName[i], kName[k]);
    f.printf(",true_x,true_y,true_z,true_vx,true_vy,true_vz,nees\n");
    const auto cell = [&f](double v) {
      if (std::isfinite(v)) f.printf(",%.17g", v); else f.printf(",");
    };
    for (const TrackerRecord& t : r.tracker_records) {
      f.printf("%d,%.9f,%d,%d,%d", t.frame, t.t, t.id, t.object, t.finite ? 1 : 0);
      for (int i = 0; i < 6; ++i) cell(t.y(i));
      for (int i = 0; i < 6; ++i)
        for (int k = i; k < 6; ++k) cell(t.P(i, k));
      for (int i = 0; i < 6; ++i) cell(t.truth(i));
      cell(t.nees);
      f.printf("\n");
    }
    f.close();
  }
  if (r.local_maps) writeLocalMapsFiles(*r.local_maps, out);
  if (r.image) {
    writeFileAtomic(out.file("image_measurements.csv"), imageMeasurementsCsv(r.image_measurements));
    writeFileAtomic(out.file("image_tracks.csv"), imageTracksCsv(r.image_tracks));
  }
  if (r.planar_body && !r.planar_body->objects.empty()) {
    // The moving objects of robot.objects at every scan, as `slambot simulate` writes a camera
    // world's (docs/output-formats.md, truth_objects.csv).
    TextFile f(out.file("truth_objects.csv"));
    f.printf("frame,t,object,name,x,y,yaw,vx,vy,yaw_rate\n");
    const std::vector<ObjectConfig>& oc = scenario.planar->objects;
    for (std::size_t k = 0; k < r.planar_body->objects.size(); ++k)
      for (std::size_t i = 0; i < r.planar_body->objects[k].size(); ++i) {
        const ObjectState& o = r.planar_body->objects[k][i];
        f.printf("%zu,%.17g,%zu,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", k, r.frames[k].t, i,
                 oc[i].name.c_str(), o.p_w.x(), o.p_w.y(), o.yaw, o.v_w.x(), o.v_w.y(), o.yaw_rate);
      }
    f.close();
  }
  {
    // The world's fixed geometry, for plots: walls and obstacles on the ground plane (a planar
    // robot's: robot.walls and robot.obstacles).
    const std::vector<WallConfig>& walls = scenario.planar ? scenario.planar->walls : scenario.world.walls;
    const std::vector<ObstacleConfig>& obstacles = scenario.planar ? scenario.planar->obstacles : scenario.world.obstacles;
    nlohmann::json w;
    w["walls"] = nlohmann::json::array();
    for (const WallConfig& c : walls)
      w["walls"].push_back({{"name", c.name},
                            {"from", {c.from.x(), c.from.y()}},
                            {"to", {c.to.x(), c.to.y()}},
                            {"height", c.height},
                            {"thickness", c.thickness}});
    w["obstacles"] = nlohmann::json::array();
    for (const ObstacleConfig& o : obstacles) {
      const bool box = o.footprint.shape == Footprint::Shape::Box;
      nlohmann::json j = {{"name", o.name},
                          {"shape", box ? "box" : "circle"},
                          {"position", {o.position.x(), o.position.y()}},
                          {"yaw", o.yaw},
                          {"height", o.footprint.height}};
      if (box)
        j["size"] = {o.footprint.size.x(), o.footprint.size.y()};
      else
        j["radius"] = o.footprint.radius;
      w["obstacles"].push_back(j);
    }
    writeFileAtomic(out.file("world.json"), w.dump(2) + "\n");
  }
  // The size and SHA-256 of every file written so far, so that a damaged folder is found
  // before it is trusted (resume, merge: batch_files::runDamage). timing.json follows: it is
  // not deterministic, and nothing reads it back. The marker (.slambot-output.json) is left
  // out: the staging folder's marker is rewritten when the folder is committed.
  nlohmann::json summary = runSummary(scenario, r);
  summary["files"] = nlohmann::json::object();
  std::error_code ec;
  for (const std::filesystem::directory_entry& e : std::filesystem::directory_iterator(out.staging(), ec)) {
    const std::string name = e.path().filename().string();
    // The output marker is bookkeeping that changes when the folder is committed.
    if (!e.is_regular_file(ec) || name == kOutputMarker) continue;
    const std::optional<FileDigest> d = digestFile(e.path());
    if (!d) throw OutputError(e.path().string() + ": cannot read back what was written");
    summary["files"][name] = {{"bytes", d->bytes}, {"sha256", d->sha256}};
  }
  if (ec) throw OutputError(out.staging() + ": cannot list: " + ec.message());
  writeFileAtomic(out.file("summary.json"), summary.dump(2) + "\n");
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
