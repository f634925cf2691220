#include "sim/vislam/vislam_run.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "sim/eval/trajectory.hpp"
#include "sim/output_dir.hpp"
#include "sim/simulate_output.hpp"

namespace sim {

namespace {

slam::StereoRig rigOf(const VislamDataset& d, VislamRunOptions::CamTImu convention) {
  slam::StereoRig rig;
  rig.fx = d.fx, rig.fy = d.fy, rig.cx = d.cx, rig.cy = d.cy, rig.b = d.baseline;
  // The course data give no image size; the principal point is near the centre of KITTI's
  // images, so the grid that spreads new landmarks spans twice it.
  rig.width = static_cast<int>(std::ceil(2.0 * d.cx));
  rig.height = static_cast<int>(std::ceil(2.0 * d.cy));
  // The stored rotation is orthonormal only to 1.4e-7 in 0027.npz: the nearest rotation (SVD),
  // so that inverse() (R^T) is the inverse.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(d.T_imu_cam.R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  rig.T_imu_cam = d.T_imu_cam;
  rig.T_imu_cam.R = svd.matrixU() * svd.matrixV().transpose();
  if (d.keys == VislamKeys::CamTImu && convention == VislamRunOptions::CamTImu::Mixed)
    rig.T_imu_cam.t = -(d.T_imu_cam.R.transpose() * d.T_imu_cam.t);  // the stored translation, as it is
  return rig;
}

double robustSd(std::vector<double> x) {
  if (x.empty()) return 0.0;
  auto mid = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double m = mid(x);
  for (double& v : x) v = std::abs(v - m);
  return 1.4826 * mid(x);
}

}  // namespace

BodyTwist bodyTwistOf(const VislamDataset& data, std::size_t k, VislamRunOptions::ImuTCamVelocities axes,
                      const Eigen::Vector3d& gyro_bias) {
  BodyTwist u{data.v_b.at(k), data.w_b.at(k)};
  if (data.keys == VislamKeys::ImuTCam && axes == VislamRunOptions::ImuTCamVelocities::Flu) {
    // forward-left-up -> forward-right-down: a rotation by pi about x (proper, so the angular
    // velocity turns like the linear one)
    const Eigen::Vector3d flip(1.0, -1.0, -1.0);
    u.v_b = u.v_b.cwiseProduct(flip);
    u.w_b = u.w_b.cwiseProduct(flip);
  }
  u.w_b -= gyro_bias;
  return u;
}

Eigen::Vector3d levelGyroBias(const VislamDataset& data, VislamRunOptions::ImuTCamVelocities axes, int frames) {
  const std::size_t n = frames < 0 ? data.size() : std::min(data.size(), static_cast<std::size_t>(frames));
  if (n < 2) throw std::invalid_argument(data.path + ": --gyro-bias level needs at least 2 frames");
  Eigen::Vector3d integral = Eigen::Vector3d::Zero();
  for (std::size_t k = 1; k < n; ++k)
    integral += 0.5 * (data.t[k] - data.t[k - 1]) *
                (bodyTwistOf(data, k - 1, axes, Eigen::Vector3d::Zero()).w_b + bodyTwistOf(data, k, axes, Eigen::Vector3d::Zero()).w_b);
  Eigen::Vector3d b = integral / (data.t[n - 1] - data.t[0]);
  b.z() = 0.0;  // a vehicle's heading need not return: the yaw bias is not seen this way
  return b;
}

slam::Mat6 VelocityNoise::W() const {
  slam::Vec6 d;
  d << linear_density.cwiseAbs2(), angular_density.cwiseAbs2();
  return d.asDiagonal();
}

VelocityNoise estimateVelocityNoise(const VislamDataset& data) {
  VelocityNoise n;
  const std::size_t T = data.size();
  if (T < 3) throw std::invalid_argument(data.path + ": too few frames (" + std::to_string(T) + ") to estimate the velocity noise");
  n.tau = (data.t.back() - data.t.front()) / static_cast<double>(T - 1);
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> dv, dw;
    for (std::size_t k = 1; k < T; ++k) {
      dv.push_back(data.v_b[k](axis) - data.v_b[k - 1](axis));
      dw.push_back(data.w_b[k](axis) - data.w_b[k - 1](axis));
    }
    n.linear_sigma(axis) = robustSd(dv) / std::sqrt(2.0);
    n.angular_sigma(axis) = robustSd(dw) / std::sqrt(2.0);
  }
  n.linear_density = n.linear_sigma * std::sqrt(n.tau);
  n.angular_density = n.angular_sigma * std::sqrt(n.tau);
  return n;
}

VislamRunResult runVislamDataset(const VislamDataset& data, const VislamRunOptions& options) {
  if (options.filter.mode == slam::VislamMode::Localize && options.map.empty())
    throw std::invalid_argument("--mode localize needs a known landmark map, which the .npz course data do not have: "
                                "give one with --map (the landmarks.csv of a slam or map run), or use slam, map "
                                "(landmarks on dead-reckoned poses) or dead_reckoning");
  if (!(options.pixel_sigma > 0.0)) throw std::invalid_argument("--pixel-sigma: expected a number > 0");
  VislamRunResult r;
  r.rig = rigOf(data, options.cam_t_imu);
  r.mode = slam::vislamModeName(options.filter.mode);
  const int n = options.frames < 0 ? static_cast<int>(data.size())
                                   : std::min(options.frames, static_cast<int>(data.size()));
  if (n < 1) throw std::invalid_argument(data.path + ": no frames to run");
  r.t0 = data.t[0];
  r.gyro_bias = options.gyro_bias_mode == VislamRunOptions::GyroBias::Level
                    ? levelGyroBias(data, options.imu_t_cam_velocities, n)
                    : options.gyro_bias_mode == VislamRunOptions::GyroBias::Given ? options.gyro_bias
                                                                                   : Eigen::Vector3d::Zero();
  slam::VislamEkf::InitialPose ip;
  ip.t0 = 0.0;  // times since the first frame
  slam::VislamEkf filter(r.rig, options.filter, ip);
  // The known map, from the first camera's frame into the world (the IMU frame at frame 0).
  for (const VislamRunOptions::MapPoint& m : options.map)
    filter.addKnownLandmark(m.id, slam::act(r.rig.T_imu_cam, m.p_c0),
                            r.rig.T_imu_cam.R * m.P * r.rig.T_imu_cam.R.transpose());
  slam::VislamOptions dr_options = options.filter;
  dr_options.mode = slam::VislamMode::DeadReckoning;
  slam::VislamEkf dr(r.rig, dr_options, ip);

  r.frames.resize(static_cast<std::size_t>(n));
  std::vector<std::vector<slam::StereoFeature>> observed(static_cast<std::size_t>(n));
  double seconds = 0.0;
  for (int k = 0; k < n; ++k) {
    const double t = data.t[static_cast<std::size_t>(k)] - r.t0;
    // The velocity of frame k holds until frame k + 1 (the course's T_{k+1} = T_k exp(tau_k u_k^)).
    slam::BodyVelocity u;
    u.t = t;
    const BodyTwist twist = bodyTwistOf(data, static_cast<std::size_t>(k), options.imu_t_cam_velocities, r.gyro_bias);
    u.v_b = twist.v_b;
    u.w_b = twist.w_b;
    slam::StereoFrame f;
    f.index = k;
    f.t = t;
    f.features = data.frames[static_cast<std::size_t>(k)];
    for (slam::StereoFeature& s : f.features) s.sigma = options.pixel_sigma;
    observed[static_cast<std::size_t>(k)] = f.features;
    const slam::SensorEvent eu{t, 1, u}, ef{t, 0, f};
    for (slam::VislamEkf* e : {&dr, &filter}) {
      const auto start = std::chrono::steady_clock::now();
      e->process(eu);
      if (!(e == &filter && r.diverged)) e->process(ef);
      if (e == &filter) seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    if (filter.diverged() && !r.diverged) {
      r.diverged = true;
      r.diverged_frame = k;
      r.divergence = filter.divergence();
    }
    VislamFrame& out = r.frames[static_cast<std::size_t>(k)];
    out.t = t;
    out.T_wi = filter.imuPose();
    out.T_wi_dr = dr.imuPose();
    out.report = filter.report();
    const auto cam = filter.camera();
    if (cam) out.P_cam = cam->P_pose;
  }
  r.seconds = seconds;
  r.rejected = filter.rejectedTotal();
  r.health = filter.health().innovation;
  r.landmarks = filter.landmarks();

  // Reprojection residuals against the final map.
  std::map<int, Eigen::Vector3d> map;
  for (const slam::LandmarkEstimate& l : r.landmarks)
    if (l.euclidean) map[l.id] = l.p_w;
  for (int k = 0; k < n; ++k) {
    VislamFrame& fr = r.frames[static_cast<std::size_t>(k)];
    double ss = 0.0;
    int count = 0;
    for (const slam::StereoFeature& s : observed[static_cast<std::size_t>(k)]) {
      const auto it = map.find(s.id);
      if (it == map.end()) continue;
      if (!(slam::cameraPoint(r.rig, fr.T_wi, it->second).z() > 0.0)) continue;
      const Eigen::Vector4d e = s.z - slam::stereoProject(r.rig, fr.T_wi, it->second);
      ss += e.squaredNorm();
      ++count;
    }
    fr.residual_count = count;
    fr.residual_rms = count > 0 ? std::sqrt(ss / (4.0 * count)) : 0.0;
  }
  return r;
}

std::vector<VislamRunOptions::MapPoint> readVislamMap(const std::string& path) {
  std::vector<CsvRow> rows;
  try {
    rows = readCsvRows(path, 12, "landmarks.csv of slambot vislam (id,x,y,z,p_xx,...,first_frame,converged)");
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  static const char* kNames[] = {"id", "x", "y", "z", "p_xx", "p_xy", "p_xz", "p_yy", "p_yz", "p_zz"};
  std::vector<VislamRunOptions::MapPoint> map;
  for (const CsvRow& r : rows) {
    double v[10];
    for (int c = 0; c < 10; ++c) {
      const std::string& cell = r.cells[static_cast<std::size_t>(c)];
      char* end = nullptr;
      v[c] = std::strtod(cell.c_str(), &end);
      if (cell.empty() || *end != '\0' || !std::isfinite(v[c]))
        throw std::invalid_argument(path + ":" + std::to_string(r.line) + ": column " + kNames[c] +
                                    ": expected a finite number, got '" + cell + "'");
    }
    VislamRunOptions::MapPoint m;
    m.id = static_cast<int>(v[0]);
    if (!(v[0] >= 0 && v[0] == m.id))
      throw std::invalid_argument(path + ":" + std::to_string(r.line) + ": column id: expected an integer >= 0");
    m.p_c0 = Eigen::Vector3d(v[1], v[2], v[3]);
    m.P << v[4], v[5], v[6], v[5], v[7], v[8], v[6], v[8], v[9];
    map.push_back(m);
  }
  if (map.empty()) throw std::invalid_argument(path + ": no landmarks");
  return map;
}

slam::SE3 cameraInFirstCamera(const VislamRunResult& r, const slam::SE3& T_wi) {
  const slam::SE3 T_wc0 = slam::compose(r.frames.front().T_wi, r.rig.T_imu_cam);
  return slam::compose(slam::inverse(T_wc0), slam::compose(T_wi, r.rig.T_imu_cam));
}

void writeVislamDirectory(const VislamDataset& data, const VislamRunResult& r, const VislamRunOptions& options,
                          const std::string& dir, bool overwrite) {
  StagedDirectory out(dir, overwrite);
  TextFile est_tum(out.file("est_cam.tum")), est_kitti(out.file("est_cam.kitti"));
  TextFile dr_tum(out.file("dr_cam.tum")), dr_kitti(out.file("dr_cam.kitti"));
  TextFile imu(out.file("est_imu.tum"));
  TextFile metrics(out.file("metrics.csv"));
  metrics.line(
      "frame,t,measured,matched,added,dropped,landmarks,nis,nis_dof,rej_nonpositive_disparity,rej_too_far,"
      "rej_vertical,rej_behind,rej_gated,residual_rms_px,residual_count,sd_x,sd_y,sd_z,sd_roll,sd_pitch,sd_yaw");
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    const VislamFrame& f = r.frames[k];
    const slam::SE3 c = cameraInFirstCamera(r, f.T_wi), d = cameraInFirstCamera(r, f.T_wi_dr);
    est_tum.printf("%s", eval::tumLine(f.t, c).c_str());
    est_kitti.printf("%s", eval::kittiLine(c).c_str());
    dr_tum.printf("%s", eval::tumLine(f.t, d).c_str());
    dr_kitti.printf("%s", eval::kittiLine(d).c_str());
    imu.printf("%s", eval::tumLine(f.t, f.T_wi).c_str());
    const slam::VislamFrameReport& p = f.report;
    const slam::VislamRejections& q = p.rejected;
    metrics.printf("%zu,%.9f,%d,%d,%d,%d,%d,%.9g,%d,%d,%d,%d,%d,%d,%.6g,%d", k, f.t, p.measured, p.matched, p.added,
                   p.dropped, p.landmarks, p.nis, p.nis_dof, q.non_positive_disparity, q.too_far, q.vertical_mismatch,
                   q.behind_camera, q.gated, f.residual_rms, f.residual_count);
    for (int i = 0; i < 6; ++i) metrics.printf(",%.6g", std::sqrt(std::max(0.0, f.P_cam(i, i))));
    metrics.line("");
  }
  // The map in the first camera's frame.
  const slam::SE3 T_c0w = slam::inverse(slam::compose(r.frames.front().T_wi, r.rig.T_imu_cam));
  TextFile lm(out.file("landmarks.csv"));
  lm.line("id,x,y,z,p_xx,p_xy,p_xz,p_yy,p_yz,p_zz,first_frame,converged");
  for (const slam::LandmarkEstimate& l : r.landmarks) {
    if (!l.euclidean) continue;
    const Eigen::Vector3d p = slam::act(T_c0w, l.p_w);
    const Eigen::Matrix3d P = T_c0w.R * l.P_p * T_c0w.R.transpose();
    lm.printf("%d,%.17g,%.17g,%.17g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d\n", l.id, p.x(), p.y(), p.z(), P(0, 0), P(0, 1),
              P(0, 2), P(1, 1), P(1, 2), P(2, 2), l.first_frame, l.converged ? 1 : 0);
  }
  for (TextFile* f : {&est_tum, &est_kitti, &dr_tum, &dr_kitti, &imu, &metrics, &lm}) f->close();

  std::vector<double> residuals;
  long residual_obs = 0;
  double residual_ss = 0.0;
  for (const VislamFrame& f : r.frames) {
    if (f.residual_count == 0) continue;
    residuals.push_back(f.residual_rms);
    residual_obs += f.residual_count;
    residual_ss += f.residual_rms * f.residual_rms * 4.0 * f.residual_count;
  }
  std::sort(residuals.begin(), residuals.end());
  const slam::VislamOptions& o = options.filter;
  nlohmann::json j;
  j["kind"] = "vislam";
  j["dataset"] = data.path;
  j["keys"] = vislamKeysName(data.keys);
  j["cam_T_imu"] = data.keys == VislamKeys::CamTImu
                       ? (options.cam_t_imu == VislamRunOptions::CamTImu::Mixed ? "mixed" : "rigid")
                       : "not in the file";
  j["imu_T_cam_velocities"] = data.keys == VislamKeys::ImuTCam
                                  ? (options.imu_t_cam_velocities == VislamRunOptions::ImuTCamVelocities::Flu ? "flu" : "stored")
                                  : "not in the file";
  j["gyro_bias"] = {{"mode", options.gyro_bias_mode == VislamRunOptions::GyroBias::Level   ? "level"
                             : options.gyro_bias_mode == VislamRunOptions::GyroBias::Given ? "given"
                                                                                            : "none"},
                    {"rad_per_s", {r.gyro_bias.x(), r.gyro_bias.y(), r.gyro_bias.z()}}};
  j["T_imu_cam"] = {{"R", {{r.rig.T_imu_cam.R(0, 0), r.rig.T_imu_cam.R(0, 1), r.rig.T_imu_cam.R(0, 2)},
                           {r.rig.T_imu_cam.R(1, 0), r.rig.T_imu_cam.R(1, 1), r.rig.T_imu_cam.R(1, 2)},
                           {r.rig.T_imu_cam.R(2, 0), r.rig.T_imu_cam.R(2, 1), r.rig.T_imu_cam.R(2, 2)}}},
                    {"t", {r.rig.T_imu_cam.t(0), r.rig.T_imu_cam.t(1), r.rig.T_imu_cam.t(2)}}};
  j["version"] = versionString();
  j["mode"] = r.mode;
  j["frames"] = r.frames.size();
  j["t0"] = r.t0;
  j["duration_s"] = r.frames.back().t;
  j["rig"] = {{"fx", r.rig.fx}, {"fy", r.rig.fy}, {"cx", r.rig.cx}, {"cy", r.rig.cy}, {"baseline", r.rig.b}};
  j["options"] = {{"pixel_sigma_px", options.pixel_sigma},
                  {"max_landmarks", o.max_landmarks},
                  {"drop_after_frames", o.drop_after_frames},
                  {"grid", {o.grid_cols, o.grid_rows}},
                  {"gate_alpha", o.gate_alpha},
                  {"max_depth", o.max_depth},
                  {"max_vertical_px", o.max_vertical_px},
                  {"first_estimate_jacobians", o.first_estimate_jacobians},
                  {"update_iterations", o.update_iterations},
                  {"landmarks", slam::vislamLandmarksName(o.landmarks)},
                  {"twist_integration", slam::vislamTwistIntegrationName(o.twist_integration)},
                  {"error_form", slam::vislamErrorFormName(o.error_form)},
                  {"W_diagonal", {o.W(0, 0), o.W(1, 1), o.W(2, 2), o.W(3, 3), o.W(4, 4), o.W(5, 5)}}};
  j["rejected"] = {{"non_positive_disparity", r.rejected.non_positive_disparity},
                   {"too_far", r.rejected.too_far},
                   {"vertical_mismatch", r.rejected.vertical_mismatch},
                   {"behind_camera", r.rejected.behind_camera},
                   {"gated", r.rejected.gated}};
  j["landmarks"] = r.landmarks.size();
  j["residuals"] = {{"observations", residual_obs},
                    {"rms_px", residual_obs > 0 ? std::sqrt(residual_ss / (4.0 * residual_obs)) : 0.0},
                    {"median_frame_rms_px", residuals.empty() ? 0.0 : residuals[residuals.size() / 2]}};
  j["diverged"] = r.diverged;
  j["diverged_frame"] = r.diverged ? nlohmann::json(r.diverged_frame) : nlohmann::json(nullptr);
  j["divergence"] = r.divergence;
  j["health"] = {{"inconsistent", r.health.inconsistent()},
                 {"first_failed_frame", r.health.inconsistent() ? nlohmann::json(r.health.first_failed_frame)
                                                                 : nlohmann::json(nullptr)},
                 {"reason", r.health.reason}};
  writeFileAtomic(out.file("summary.json"), j.dump(2) + "\n");
  const nlohmann::json timing = {{"filter_seconds", r.seconds},
                                 {"ms_per_frame", 1e3 * r.seconds / static_cast<double>(r.frames.size())}};
  writeFileAtomic(out.file("timing.json"), timing.dump(2) + "\n");
  out.commit();
}

}  // namespace sim
