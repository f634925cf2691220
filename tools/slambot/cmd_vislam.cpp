// `slambot vislam`: the visual-inertial EKF on SE(3) over a KITTI course dataset (.npz), with
// dead reckoning beside it (docs/vislam.md, "Running it on KITTI").
#include <cmath>
#include <cstdio>
#include <iostream>
#include <stdexcept>
#include <string>

#include "cli_common.hpp"
#include "sim/output_dir.hpp"
#include "sim/vislam/vislam_run.hpp"

namespace {

struct VislamArgs {
  std::string file, out, mode = "slam", map;
  int features = 200;
  int frames = -1;
  int drop_after = 10;
  double pixel_sigma = 1.5;  // the NIS rule on 0027.npz: NIS per dof 1.06 (docs/vislam.md)
  double linear_noise = -1.0, angular_noise = -1.0;  // [m/s/sqrt(Hz)], [rad/s/sqrt(Hz)]; < 0: from the data
  double max_depth = 60.0;
  double gate_alpha = 1e-3;
  std::string fej = "on";
  std::string error_form = "invariant";
  std::string cam_t_imu = "mixed";
  std::string velocity_axes = "flu";  // 03.npz: the OXTS velocities against KITTI-360's FRD extrinsic (docs/vislam.md)
  std::string gyro_bias = "none";     // none, level, or "x,y,z" [rad/s]
  std::string landmarks = "anchored_inverse_depth";  // KITTI 07: APE 7.32 m against 8.55 m with xyz (docs/vislam.md)
  std::string twist = "trapezoid";  // the course velocities are 10 Hz: the hold error is large in turns
  int iterations = 1;
  bool force = false;
};

// "x,y,z" in rad/s, each finite.
Eigen::Vector3d parseGyroBias(const std::string& text) {
  Eigen::Vector3d b;
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find(',', pos) : text.size();
    const std::string part = end == std::string::npos ? std::string() : text.substr(pos, end - pos);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (part.empty() || used != part.size() || !std::isfinite(v))
      throw std::invalid_argument("--gyro-bias: expected none, level or three numbers x,y,z [rad/s]; got '" + text + "'");
    b(i) = v;
    pos = end + 1;
  }
  return b;
}

int runVislam(const VislamArgs& a) {
  if (!a.out.empty()) sim::checkOutputTarget(a.out, a.force);  // before the run
  sim::VislamRunOptions o;
  using M = slam::VislamMode;
  o.filter.mode = a.mode == "slam" ? M::Slam : a.mode == "map" ? M::Map : a.mode == "localize" ? M::Localize : M::DeadReckoning;
  o.filter.max_landmarks = a.features;
  o.filter.drop_after_frames = a.drop_after;
  o.filter.max_depth = a.max_depth;
  o.filter.gate_alpha = a.gate_alpha;
  o.filter.first_estimate_jacobians = a.fej == "on";
  o.filter.error_form = a.error_form == "invariant" ? slam::VislamErrorForm::Invariant : slam::VislamErrorForm::Body;
  if (a.error_form == "body" && a.landmarks == "anchored_inverse_depth")
    throw std::invalid_argument("--error-form body needs --landmarks xyz (anchored inverse-depth landmarks are defined "
                                "with the invariant error form's world-frame anchor errors)");
  o.filter.landmarks = a.landmarks == "anchored_inverse_depth" ? slam::VislamLandmarks::AnchoredInverseDepth : slam::VislamLandmarks::Xyz;
  o.filter.twist_integration = a.twist == "trapezoid" ? slam::VislamTwistIntegration::Trapezoid : slam::VislamTwistIntegration::Hold;
  o.filter.update_iterations = a.iterations;
  o.pixel_sigma = a.pixel_sigma;
  o.cam_t_imu = a.cam_t_imu == "rigid" ? sim::VislamRunOptions::CamTImu::Rigid : sim::VislamRunOptions::CamTImu::Mixed;
  o.frames = a.frames;
  o.imu_t_cam_velocities = a.velocity_axes == "stored" ? sim::VislamRunOptions::ImuTCamVelocities::Stored
                                                       : sim::VislamRunOptions::ImuTCamVelocities::Flu;
  if (a.gyro_bias == "none") {
    o.gyro_bias_mode = sim::VislamRunOptions::GyroBias::None;
  } else if (a.gyro_bias == "level") {
    o.gyro_bias_mode = sim::VislamRunOptions::GyroBias::Level;
  } else {
    o.gyro_bias_mode = sim::VislamRunOptions::GyroBias::Given;
    o.gyro_bias = parseGyroBias(a.gyro_bias);
  }
  if (!a.map.empty()) {
    if (a.mode != "localize") throw std::invalid_argument("--map is for --mode localize");
    o.map = sim::readVislamMap(a.map);
  }

  sim::VislamDataset data;
  try {
    data = sim::loadVislamNpz(a.file);
  } catch (const sim::NpzError& e) {
    std::cerr << "slambot vislam: " << e.what() << "\n";
    return cli::kExitBadInput;
  }
  const sim::VelocityNoise noise = sim::estimateVelocityNoise(data);
  slam::Vec6 w = noise.W().diagonal();
  if (a.linear_noise >= 0) w.head<3>().setConstant(a.linear_noise * a.linear_noise);
  if (a.angular_noise >= 0) w.tail<3>().setConstant(a.angular_noise * a.angular_noise);
  o.filter.W = w.asDiagonal();
  const std::string problem = slam::validateVislamOptions(o.filter);
  if (!problem.empty()) throw std::invalid_argument(problem);
  std::printf("velocity noise from the data: %.3g %.3g %.3g m/s and %.3g %.3g %.3g rad/s per sample%s\n",
              noise.linear_sigma.x(), noise.linear_sigma.y(), noise.linear_sigma.z(), noise.angular_sigma.x(),
              noise.angular_sigma.y(), noise.angular_sigma.z(),
              a.linear_noise >= 0 || a.angular_noise >= 0 ? " (overridden on the command line)" : " (W matched to it)");
  std::printf("dataset       %s (%s): %zu frames over %.1f s, %d features, %zu observations (%d to %d a frame)\n",
              a.file.c_str(), sim::vislamKeysName(data.keys), data.size(), data.t.back() - data.t.front(),
              data.num_features, data.summary.observations, data.summary.min_observed, data.summary.max_observed);
  const sim::VislamRunResult r = sim::runVislamDataset(data, o);
  if (o.gyro_bias_mode != sim::VislamRunOptions::GyroBias::None)
    std::printf("gyro bias     %.3g %.3g %.3g rad/s subtracted (%s)\n", r.gyro_bias.x(), r.gyro_bias.y(), r.gyro_bias.z(),
                a.gyro_bias == "level" ? "level: mean roll and pitch rates" : "given");
  if (!a.out.empty()) sim::writeVislamDirectory(data, r, o, a.out, a.force);
  std::printf("mode          %s, at most %d landmarks, pixel sd %g px\n", r.mode.c_str(), a.features, a.pixel_sigma);
  std::printf("rejected      %d non-positive disparity, %d too far, %d vertical mismatch, %d behind, %d gated\n",
              r.rejected.non_positive_disparity, r.rejected.too_far, r.rejected.vertical_mismatch,
              r.rejected.behind_camera, r.rejected.gated);
  if (r.diverged)
    std::printf("diverged      at frame %d: %s\n", r.diverged_frame, r.divergence.c_str());
  std::printf("health        %s\n", r.health.inconsistent() ? ("inconsistent: " + r.health.reason).c_str() : "ok");
  const slam::SE3 last = sim::cameraInFirstCamera(r, r.frames.back().T_wi);
  const slam::SE3 last_dr = sim::cameraInFirstCamera(r, r.frames.back().T_wi_dr);
  std::printf("final camera  [%.2f %.2f %.2f] m (dead reckoning [%.2f %.2f %.2f] m), in the first camera's frame\n",
              last.t.x(), last.t.y(), last.t.z(), last_dr.t.x(), last_dr.t.y(), last_dr.t.z());
  std::printf("landmarks     %zu in the map\n", r.landmarks.size());
  std::printf("filter time   %.3f ms per frame (%.1fx faster than the data rate)\n",
              1e3 * r.seconds / static_cast<double>(r.frames.size()),
              r.frames.back().t / std::max(r.seconds, 1e-9));
  if (!a.out.empty()) std::printf("written       %s/\n", a.out.c_str());
  return cli::kExitOk;
}

const cli::RegisterCommand kVislam(37, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<VislamArgs>();
  CLI::App* c = app.add_subcommand(
      "vislam", "Run the visual-inertial EKF on SE(3) over a KITTI course dataset (.npz), with dead reckoning beside it");
  c->add_option("file", a->file, "The .npz dataset (time_stamps, features, velocities, K, b, extrinsic)")->required();
  c->add_option("--out", a->out, "Output folder (must not exist unless --force)")->check(cli::kFolderName);
  c->add_option("--mode", a->mode, "slam, map (landmarks on dead-reckoned poses) or dead_reckoning")
      ->check(CLI::IsMember({"slam", "map", "localize", "dead_reckoning"}))
      ->capture_default_str();
  c->add_option("--map", a->map, "--mode localize: the known map, the landmarks.csv of a slam or map run");
  c->add_option("--features", a->features, "Landmarks in the state at most")->check(CLI::Range(1, 2000))->capture_default_str();
  c->add_option("--frames", a->frames, "Run only the first N frames")->check(CLI::PositiveNumber);
  c->add_option("--drop-after", a->drop_after, "Frames without a fused measurement before a landmark leaves the state")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--pixel-sigma", a->pixel_sigma, "sd of each stereo pixel coordinate [px]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--linear-noise", a->linear_noise,
                 "Process noise density of the linear velocity [m/s/sqrt(Hz)] (default: estimated from the data)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--angular-noise", a->angular_noise,
                "Process noise density of the angular velocity [rad/s/sqrt(Hz)] (default: estimated from the data)")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--max-depth", a->max_depth, "Landmarks farther than this are not used [m]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--gate-alpha", a->gate_alpha, "Test size of each measurement's chi-square gate (0: off)")
      ->check(CLI::Range(0.0, 0.999999))
      ->capture_default_str();
  c->add_option("--fej", a->fej, "First-estimate Jacobians for landmarks: on or off")
      ->check(CLI::IsMember({"on", "off"}))
      ->capture_default_str();
  c->add_option("--error-form", a->error_form,
                 "The error the covariance is of: body (right perturbation, landmarks additive) or invariant (docs/vislam.md)")
      ->check(CLI::IsMember({"body", "invariant"}))
      ->capture_default_str();
  c->add_option("--cam-t-imu", a->cam_t_imu,
                 "A cam_T_imu file's extrinsic: mixed (rotation IMU to camera, translation the camera in the IMU frame) or "
                 "rigid (a rigid transform, inverted); docs/vislam.md")
      ->check(CLI::IsMember({"mixed", "rigid"}))
      ->capture_default_str();
  c->add_option("--velocity-axes", a->velocity_axes,
                 "An imu_T_cam file's velocities: flu (forward-left-up, rotated into the extrinsic's forward-right-down IMU "
                 "frame; KITTI-360) or stored (in the extrinsic's frame as stored); docs/vislam.md")
      ->check(CLI::IsMember({"flu", "stored"}))
      ->capture_default_str();
  c->add_option("--gyro-bias", a->gyro_bias,
                 "Constant gyro bias subtracted from the angular velocity: none, level (the mean roll and pitch rates of the "
                 "drive; docs/vislam.md) or x,y,z [rad/s]")
      ->capture_default_str();
  c->add_option("--landmarks", a->landmarks,
                 "Landmark parametrization: xyz, or anchored_inverse_depth (needs --error-form invariant; docs/vislam.md)")
      ->check(CLI::IsMember({"xyz", "anchored_inverse_depth"}))
      ->capture_default_str();
  c->add_option("--twist", a->twist,
                 "Twist between two velocity samples: hold (the earlier one) or trapezoid (their mean; docs/vislam.md)")
      ->check(CLI::IsMember({"hold", "trapezoid"}))
      ->capture_default_str();
  c->add_option("--iterations", a->iterations, "Gauss-Newton iterations of each frame's update (1: the EKF)")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  return [a, c]() { return *c ? runVislam(*a) : -1; };
});

}  // namespace
