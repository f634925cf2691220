#include "sim/export/dataset_export.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <stdexcept>

#include "render/gl/gl_renderer.hpp"
#include "sim/eval/trajectory.hpp"
#include "sim/image_sensor.hpp"
#include "sim/output_dir.hpp"
#include "sim/render_output.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulate_output.hpp"
#include "sim/simulation.hpp"
#include "slam/geometry/quaternion.hpp"
#include "viz/image_files.hpp"

namespace sim {

namespace fs = std::filesystem;

const char* datasetFormatName(DatasetFormat f) {
  switch (f) {
    case DatasetFormat::Euroc: return "euroc";
    case DatasetFormat::TumRgbd: return "tum-rgbd";
    case DatasetFormat::Kitti: return "kitti";
  }
  return "?";
}

bool parseDatasetFormat(const std::string& name, DatasetFormat* out) {
  for (DatasetFormat f : {DatasetFormat::Euroc, DatasetFormat::TumRgbd, DatasetFormat::Kitti})
    if (name == datasetFormatName(f)) {
      *out = f;
      return true;
    }
  return false;
}

namespace {

template <class Write>
void writeOrThrow(Write&& write) {
  try {
    write();
  } catch (const std::runtime_error& e) {
    throw OutputError(e.what());
  }
}

void makeDirs(const StagedDirectory& dir, const std::string& rel) {
  std::error_code ec;
  fs::create_directories(fs::path(dir.staging()) / rel, ec);
  if (ec) throw OutputError("cannot create " + (fs::path(dir.staging()) / rel).string() + ": " + ec.message());
}

std::int64_t nanoseconds(double t) { return std::llround(t * 1e9); }

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

/// The 16 numbers of T as a 4x4 matrix, row-major, "%.17g" with ", " between them.
std::string matrixRowMajor(const slam::SE3& T) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = T.R;
  M.topRightCorner<3, 1>() = T.t;
  std::string s;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) s += (s.empty() ? "" : ", ") + format("%.17g", M(i, j));
  return s;
}

nlohmann::json matrixJson(const slam::SE3& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({T.R(i, 0), T.R(i, 1), T.R(i, 2), T.t(i)});
  rows.push_back({0.0, 0.0, 0.0, 1.0});
  return rows;
}

slam::SE3 makeSE3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  slam::SE3 T = slam::SE3::Identity();
  T.R = R;
  T.t = t;
  return T;
}

/// The renderer's depth (along the optical axis) in TUM's encoding: 5000 per metre, 0 for no
/// surface; depths that do not fit 16 bits are 0 too (counted).
std::vector<std::uint16_t> tumDepth(const render::RenderedImage& img, std::int64_t* clipped) {
  std::vector<std::uint16_t> d(static_cast<std::size_t>(img.width) * img.height, 0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double z = img.depth_m[i];
    if (!std::isfinite(z)) continue;
    const long v = std::lround(z * 5000.0);
    if (v > 65535) {
      ++*clipped;
      continue;
    }
    d[i] = static_cast<std::uint16_t>(std::max(v, 1L));
  }
  return d;
}

/// One rendered camera: colour and grey of the left (and right) camera at a frame.
struct Views {
  render::RenderedImage left, right;
  slam::GrayImage left_grey, right_grey;
};

class Exporter {
 public:
  Exporter(const Scenario& s, const ExportOptions& o, StagedDirectory& dir, ExportOutcome& out)
      : s_(s), o_(o), dir_(dir), out_(out) {}

  void run(int first, int end) {
    Simulation sim(s_, o_.run);
    render::GlRenderer renderer(s_.camera.intrinsics, sim.world().staticSolids(), rendererOptions(s_));
    renderer_desc_ = renderer.glDescription();
    begin();
    Views v;
    double t_first = 0.0;
    while (sim.nextIndex() < end) {
      const SimFrame& f = sim.step();
      if (f.index < first) continue;
      if (f.index == first) t_first = f.t;
      const int k = f.index - first;
      renderer.render(sim.world().scene(s_.camera.intrinsics, f.camera.T_wc), &v.left);
      v.left_grey = greyFromRgb(v.left);
      if (s_.sensor.stereo) {
        renderer.render(sim.world().scene(s_.camera.intrinsics, compose(f.camera.T_wc, T_c0_c1())), &v.right);
        v.right_grey = greyFromRgb(v.right);
      }
      truth_cam_.push_back(eval::tumLine(f.t, f.camera.T_wc));
      for (std::size_t j = 0; j < f.objects.size(); ++j) {
        const ObjectState& ob = f.objects[j];
        char buf[256];
        std::snprintf(buf, sizeof buf, "%d,%.9f,%zu,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", f.index, f.t, j,
                      ob.p_w.x(), ob.p_w.y(), ob.yaw, ob.v_w.x(), ob.v_w.y(), ob.yaw_rate);
        truth_objects_ += buf;
      }
      frame(f, k, t_first, v);
      if (o_.progress) o_.progress(k + 1, end - first);
    }
    finish();
    writeTruth();
  }

  nlohmann::json& json() { return j_; }
  const std::string& rendererDescription() const { return renderer_desc_; }

 private:
  slam::SE3 T_c0_c1() const {
    return makeSE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(s_.sensor.stereo ? s_.sensor.stereo->baseline : 0.0, 0, 0));
  }
  std::string path(const std::string& rel) const { return dir_.file(rel); }
  void note(const std::string& n) { out_.notes.push_back(n); }

  // ---- per format -------------------------------------------------------------------------
  void begin() {
    switch (o_.format) {
      case DatasetFormat::Euroc: beginEuroc(); break;
      case DatasetFormat::TumRgbd: beginTum(); break;
      case DatasetFormat::Kitti: beginKitti(); break;
    }
  }
  void frame(const SimFrame& f, int k, double t_first, const Views& v) {
    switch (o_.format) {
      case DatasetFormat::Euroc: frameEuroc(f, t_first, v); break;
      case DatasetFormat::TumRgbd: frameTum(f, v); break;
      case DatasetFormat::Kitti: frameKitti(f, k, t_first, v); break;
    }
  }
  void finish() {
    switch (o_.format) {
      case DatasetFormat::Euroc: finishEuroc(); break;
      case DatasetFormat::TumRgbd: finishTum(); break;
      case DatasetFormat::Kitti: finishKitti(); break;
    }
  }

  // ---- EuRoC MAV (ASL folder layout) --------------------------------------------------------
  // Body frame B = the IMU frame of the scenario's first IMU (as in EuRoC, where imu0's T_BS is
  // the identity), or cam0's frame when there is no IMU. The ground truth is B's pose.
  void beginEuroc() {
    has_imu_ = !s_.imus.empty();
    if (has_imu_) {
      imu_ = s_.imus.front();
      T_b_c0_ = inverse(makeSE3(imu_.R_ci, imu_.t_ci));  // T_ci maps IMU to camera: T_BS = T_ic
      if (s_.imus.size() > 1)
        note("EuRoC has one IMU (imu0): only the scenario's first IMU (sensor id " + std::to_string(imu_.id) +
             ") is exported");
    } else {
      note("the scenario has no IMU: no imu0 folder, and the body frame B is cam0's");
    }
    makeDirs(dir_, "mav0/cam0/data");
    cams_.push_back(std::make_unique<TextFile>(path("mav0/cam0/data.csv")));
    if (s_.sensor.stereo) {
      makeDirs(dir_, "mav0/cam1/data");
      cams_.push_back(std::make_unique<TextFile>(path("mav0/cam1/data.csv")));
    }
    for (auto& c : cams_) c->printf("#timestamp [ns],filename\n");
    makeDirs(dir_, "mav0/state_groundtruth_estimate0");
    gt_ = std::make_unique<TextFile>(path("mav0/state_groundtruth_estimate0/data.csv"));
    gt_->printf(
        "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
        "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
        "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n");
    if (has_imu_) {
      makeDirs(dir_, "mav0/imu0");
      imu_csv_ = std::make_unique<TextFile>(path("mav0/imu0/data.csv"));
      imu_csv_->printf(
          "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
          "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n");
    }
    times_ = std::make_unique<TextFile>(path("timestamps.txt"));
  }

  void gtRow(double t, const slam::SE3& T_wb, const Eigen::Vector3d& v_w, const Eigen::Vector3d& bg,
             const Eigen::Vector3d& ba) {
    const Eigen::Vector4d q = slam::rotationToQuat(T_wb.R);  // (w, x, y, z), EuRoC's order
    gt_->printf("%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                static_cast<long long>(nanoseconds(t)), T_wb.t.x(), T_wb.t.y(), T_wb.t.z(), q[0], q[1], q[2], q[3],
                v_w.x(), v_w.y(), v_w.z(), bg.x(), bg.y(), bg.z(), ba.x(), ba.y(), ba.z());
  }

  void frameEuroc(const SimFrame& f, double t_first, const Views& v) {
    const long long ns = nanoseconds(f.t);
    const std::string name = std::to_string(ns) + ".png";
    writeOrThrow([&] {
      viz::writeGray8Png(path("mav0/cam0/data/" + name), v.left_grey.width, v.left_grey.height,
                         v.left_grey.pixels.data());
    });
    cams_[0]->printf("%lld,%s\n", ns, name.c_str());
    if (s_.sensor.stereo) {
      writeOrThrow([&] {
        viz::writeGray8Png(path("mav0/cam1/data/" + name), v.right_grey.width, v.right_grey.height,
                           v.right_grey.pixels.data());
      });
      cams_[1]->printf("%lld,%s\n", ns, name.c_str());
    }
    times_->printf("%lld\n", ns);
    if (has_imu_) {
      for (const ImuReading& r : f.imu) {
        if (r.sensor != imu_.id || r.sample.t < t_first) continue;
        const slam::ImuSample& m = r.sample;
        imu_csv_->printf("%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(nanoseconds(m.t)),
                         m.gyro_b.x(), m.gyro_b.y(), m.gyro_b.z(), m.accel_b.x(), m.accel_b.y(), m.accel_b.z());
        gtRow(m.t, r.T_wi, r.v_wi, r.gyro_bias, r.accel_bias);
        ++out_.imu_samples;
      }
    } else {
      gtRow(f.t, f.camera.T_wc, f.camera.v_w, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    }
  }

  void cameraYaml(const std::string& rel, const std::string& comment, const slam::SE3& T_BS) {
    const slam::Pinhole& c = s_.camera.intrinsics;
    TextFile y(path(rel));
    y.printf("# EuRoC/ASL sensor description, written by slambot export (docs/export.md).\n");
    y.printf("sensor_type: camera\ncomment: %s\n\n", comment.c_str());
    y.printf("# T_BS: this camera's frame S in the body frame B (p_B = T_BS p_S), row-major.\n");
    y.printf("T_BS:\n  cols: 4\n  rows: 4\n  data: [%s]\n\n", matrixRowMajor(T_BS).c_str());
    y.printf("rate_hz: %.17g\nresolution: [%d, %d]\ncamera_model: pinhole\n", s_.camera.frame_rate, c.width, c.height);
    y.printf("intrinsics: [%.17g, %.17g, %.17g, %.17g] # fu, fv, cu, cv [px]; pixel centres at integers\n", c.fx,
             c.fy, c.cx, c.cy);
    y.printf("distortion_model: radial-tangential\ndistortion_coefficients: [0, 0, 0, 0]\n");
    y.close();
  }

  void finishEuroc() {
    for (auto& c : cams_) c->close();
    gt_->close();
    times_->close();
    cameraYaml("mav0/cam0/sensor.yaml", "slambot left (or only) camera", T_b_c0_);
    nlohmann::json sensors = {{"cam0", {{"T_BS", matrixJson(T_b_c0_)}}}};
    if (s_.sensor.stereo) {
      const slam::SE3 T_b_c1 = compose(T_b_c0_, T_c0_c1());
      cameraYaml("mav0/cam1/sensor.yaml", "slambot right camera (rectified pair with cam0)", T_b_c1);
      sensors["cam1"] = {{"T_BS", matrixJson(T_b_c1)}};
    }
    if (has_imu_) {
      imu_csv_->close();
      TextFile y(path("mav0/imu0/sensor.yaml"));
      y.printf("# EuRoC/ASL sensor description, written by slambot export (docs/export.md).\n");
      y.printf("sensor_type: imu\ncomment: slambot IMU, sensor id %d (white noise and bias random walk)\n\n", imu_.id);
      y.printf("# The IMU frame is the body frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [%s]\n\n",
               matrixRowMajor(slam::SE3::Identity()).c_str());
      y.printf("rate_hz: %.17g\n", imu_.rate_hz);
      y.printf("gyroscope_noise_density: %.17g # [rad/s/sqrt(Hz)]\n", imu_.gyro_noise_density);
      y.printf("gyroscope_random_walk: %.17g # [rad/s^2/sqrt(Hz)]\n", imu_.gyro_random_walk);
      y.printf("accelerometer_noise_density: %.17g # [m/s^2/sqrt(Hz)]\n", imu_.accel_noise_density);
      y.printf("accelerometer_random_walk: %.17g # [m/s^3/sqrt(Hz)]\n", imu_.accel_random_walk);
      y.close();
      sensors["imu0"] = {{"T_BS", matrixJson(slam::SE3::Identity())}, {"sensor_id", imu_.id}};
    }
    {
      TextFile y(path("mav0/state_groundtruth_estimate0/sensor.yaml"));
      y.printf("# EuRoC/ASL sensor description, written by slambot export (docs/export.md).\n");
      y.printf("sensor_type: visual-inertial\ncomment: slambot ground truth of the body frame B in the world R\n\n");
      y.printf("T_BS:\n  cols: 4\n  rows: 4\n  data: [%s]\n", matrixRowMajor(slam::SE3::Identity()).c_str());
      y.close();
    }
    j_["frames_convention"] = {
        {"world", "R = slambot's world W (z up, ground z = 0)"},
        {"body", has_imu_ ? "B = the IMU frame of imu0 (T_BS of imu0 is the identity)" : "B = cam0's frame (no IMU)"},
        {"ground_truth", has_imu_ ? "pose, velocity and biases of B at every IMU sample (state_groundtruth_estimate0)"
                                  : "pose and velocity of B at every frame; biases 0"},
        {"camera_pose", "T_W_cam0 = T_W_B * T_BS(cam0): the ground truth is the body's, not the camera's"},
        {"timestamps", "slambot time t in integer nanoseconds (frame 0 at 0)"},
        {"images", "8-bit grey PNG, luma 0.299 R + 0.587 G + 0.114 B of the rendered colour"}};
    j_["sensors"] = sensors;
  }

  // ---- TUM RGB-D --------------------------------------------------------------------------
  void beginTum() {
    makeDirs(dir_, "rgb");
    makeDirs(dir_, "depth");
    rgb_txt_ = std::make_unique<TextFile>(path("rgb.txt"));
    depth_txt_ = std::make_unique<TextFile>(path("depth.txt"));
    gt_ = std::make_unique<TextFile>(path("groundtruth.txt"));
    rgb_txt_->printf("# color images\n# file: '%s' (slambot export)\n# timestamp filename\n", s_.name.c_str());
    depth_txt_->printf("# depth maps\n# file: '%s' (slambot export)\n# timestamp filename\n", s_.name.c_str());
    gt_->printf("# ground truth trajectory\n# file: '%s' (slambot export)\n# timestamp tx ty tz qx qy qz qw\n",
                s_.name.c_str());
    if (s_.sensor.stereo) note("TUM RGB-D has one camera: the right camera of the stereo pair is not exported");
    if (!s_.imus.empty())
      note("TUM RGB-D's accelerometer.txt is the Kinect's tilt sensor: the scenario's IMU is not exported");
  }

  void frameTum(const SimFrame& f, const Views& v) {
    const std::string t = format("%.6f", f.t);
    writeOrThrow([&] { viz::writeRgbPng(path("rgb/" + t + ".png"), v.left.width, v.left.height, v.left.rgb.data()); });
    const std::vector<std::uint16_t> d = tumDepth(v.left, &out_.depth_clipped);
    writeOrThrow([&] { viz::writeGray16Png(path("depth/" + t + ".png"), v.left.width, v.left.height, d.data()); });
    rgb_txt_->printf("%s rgb/%s.png\n", t.c_str(), t.c_str());
    depth_txt_->printf("%s depth/%s.png\n", t.c_str(), t.c_str());
    // Camera (optical centre) pose in slambot's world, as TUM's ground truth is the colour camera's.
    gt_->printf("%s", eval::tumLine(f.t, f.camera.T_wc).c_str());
  }

  void finishTum() {
    rgb_txt_->close();
    depth_txt_->close();
    gt_->close();
    const slam::Pinhole& c = s_.camera.intrinsics;
    TextFile cal(path("calibration.txt"));
    cal.printf("# intrinsics of the colour camera (and of the registered depth), as TUM lists them:\n");
    cal.printf("# fx fy cx cy d0 d1 d2 d3 d4 [px]; pixel centres at integers; depth PNG: 5000 per metre\n");
    cal.printf("%.17g %.17g %.17g %.17g 0 0 0 0 0\n", c.fx, c.fy, c.cx, c.cy);
    cal.close();
    j_["frames_convention"] = {
        {"world", "slambot's world W (z up, ground z = 0)"},
        {"ground_truth", "groundtruth.txt: T_W_cam (camera to world) of the colour camera at every frame"},
        {"timestamps", "slambot time t [s], 6 decimals in names and lists; rgb and depth share them"},
        {"depth", "16-bit PNG, depth along the optical axis x 5000 (1 = 0.2 mm), 0 = no surface or beyond 13.107 m"}};
  }

  // ---- KITTI odometry ---------------------------------------------------------------------
  void beginKitti() {
    seq_ = "sequences/" + o_.sequence;
    makeDirs(dir_, seq_ + "/image_0");
    makeDirs(dir_, seq_ + "/image_2");
    if (s_.sensor.stereo) {
      makeDirs(dir_, seq_ + "/image_1");
      makeDirs(dir_, seq_ + "/image_3");
    } else {
      note("mono scenario: no image_1 / image_3; calib.txt's P1 and P3 repeat P0 and P2 (zero baseline)");
    }
    makeDirs(dir_, "poses");
    times_ = std::make_unique<TextFile>(path(seq_ + "/times.txt"));
    poses_ = std::make_unique<TextFile>(path("poses/" + o_.sequence + ".txt"));
    if (!s_.imus.empty()) note("KITTI odometry has no IMU: the scenario's IMU is not exported");
    note("KITTI odometry has no velodyne here: calib.txt's Tr is the identity");
  }

  void frameKitti(const SimFrame& f, int k, double t_first, const Views& v) {
    char name[32];
    std::snprintf(name, sizeof name, "%06d.png", k);
    auto grey = [&](const std::string& folder, const slam::GrayImage& g) {
      writeOrThrow([&] { viz::writeGray8Png(path(seq_ + "/" + folder + "/" + name), g.width, g.height, g.pixels.data()); });
    };
    auto colour = [&](const std::string& folder, const render::RenderedImage& im) {
      writeOrThrow([&] { viz::writeRgbPng(path(seq_ + "/" + folder + "/" + name), im.width, im.height, im.rgb.data()); });
    };
    grey("image_0", v.left_grey);
    colour("image_2", v.left);
    if (s_.sensor.stereo) {
      grey("image_1", v.right_grey);
      colour("image_3", v.right);
    }
    times_->printf("%e\n", f.t - t_first);
    if (k == 0) T_w_c0first_ = f.camera.T_wc;
    poses_->printf("%s", eval::kittiLine(compose(inverse(T_w_c0first_), f.camera.T_wc)).c_str());
  }

  void finishKitti() {
    times_->close();
    poses_->close();
    const slam::Pinhole& c = s_.camera.intrinsics;
    const double b = s_.sensor.stereo ? s_.sensor.stereo->baseline : 0.0;
    auto P = [&](double tx) {
      char buf[512];
      std::snprintf(buf, sizeof buf, "%e %e %e %e %e %e %e %e %e %e %e %e", c.fx, 0.0, c.cx, tx, 0.0, c.fy, c.cy, 0.0,
                    0.0, 0.0, 1.0, 0.0);
      return std::string(buf);
    };
    TextFile cal(path(seq_ + "/calib.txt"));
    cal.printf("P0: %s\nP1: %s\nP2: %s\nP3: %s\n", P(0).c_str(), P(-c.fx * b).c_str(), P(0).c_str(),
               P(-c.fx * b).c_str());
    cal.printf("Tr: %e %e %e %e %e %e %e %e %e %e %e %e\n", 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    cal.close();
    j_["frames_convention"] = {
        {"poses", "poses/<seq>.txt: T_cam0first_cam0 per frame, the left camera in the frame of the first exported "
                  "frame's left camera (KITTI's convention); T_W_cam0first is in export.json"},
        {"world_from_first_camera", matrixJson(T_w_c0first_)},
        {"calib", "P0..P3 = K [I | t] of the rectified cameras; P1, P3 the right camera with t_x = -fx b"},
        {"images", "image_0/1: 8-bit grey (left/right), image_2/3: colour of the same cameras (at cam0/cam1's "
                   "positions, unlike KITTI's offset colour cameras)"},
        {"timestamps", "times.txt: seconds since the first exported frame"}};
  }

  void writeTruth() {
    makeDirs(dir_, "slambot");
    TextFile cam(path("slambot/truth_cam.tum"));
    cam.printf("# t tx ty tz qx qy qz qw  (true T_wc of the (left) camera in slambot's world, slambot time)\n");
    for (const std::string& l : truth_cam_) cam.printf("%s", l.c_str());
    cam.close();
    TextFile obj(path("slambot/truth_objects.csv"));
    obj.printf("frame,t,object,x,y,yaw,vx,vy,yaw_rate\n%s", truth_objects_.c_str());
    obj.close();
  }

  const Scenario& s_;
  const ExportOptions& o_;
  StagedDirectory& dir_;
  ExportOutcome& out_;
  nlohmann::json j_;
  std::string renderer_desc_;
  std::vector<std::string> truth_cam_;
  std::string truth_objects_;
  // EuRoC
  bool has_imu_ = false;
  ImuConfig imu_;
  slam::SE3 T_b_c0_ = slam::SE3::Identity();
  std::vector<std::unique_ptr<TextFile>> cams_;
  std::unique_ptr<TextFile> gt_, imu_csv_, times_;
  // TUM
  std::unique_ptr<TextFile> rgb_txt_, depth_txt_;
  // KITTI
  std::string seq_;
  std::unique_ptr<TextFile> poses_;
  slam::SE3 T_w_c0first_ = slam::SE3::Identity();
};

}  // namespace

ExportOutcome exportDataset(const Scenario& scenario, const ExportOptions& o) {
  const int first = o.first, end = renderedFrameEnd(scenario, o.first, o.end);
  if (o.format == DatasetFormat::Kitti && !std::regex_match(o.sequence, std::regex("[0-9][0-9]")))
    throw std::invalid_argument("--sequence '" + o.sequence + "': expected two digits, e.g. 00 (KITTI's folder names)");
  Scenario s = scenario;
  ExportOutcome out;
  out.scenario_hash = scenarioHash(scenario);
  out.stereo = s.sensor.stereo.has_value();
  // EuRoC's IMU gives angular rate and specific force: an IMU with velocity output (the course
  // data's form) is exported with its inertial readings (same streams, inertial noise densities).
  if (o.format == DatasetFormat::Euroc)
    for (ImuConfig& imu : s.imus)
      if (imu.output == ImuConfig::Output::Velocity) {
        imu.output = ImuConfig::Output::Inertial;
        out.notes.push_back("IMU " + std::to_string(imu.id) +
                            " gives body velocities in the scenario; exported as its inertial readings (gyro and "
                            "accelerometer, the densities of its section)");
      }

  StagedDirectory dir(o.out, o.overwrite);
  Exporter ex(s, o, dir, out);
  ex.run(first, end);
  out.frames = end - first;

  nlohmann::json& j = ex.json();
  j["format"] = datasetFormatName(o.format);
  j["scenario"] = s.name;
  j["scenario_hash"] = out.scenario_hash;
  j["seed"] = s.seed;
  j["run"] = o.run;
  j["version"] = versionString();
  j["renderer"] = ex.rendererDescription();
  j["frames"] = {{"first", first}, {"end", end}, {"count", out.frames}, {"rate_hz", s.camera.frame_rate}};
  const slam::Pinhole& c = s.camera.intrinsics;
  j["camera"] = {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width}, {"height", c.height},
                 {"pixel_centres", "integer: pixel (0, 0) covers [-0.5, 0.5) x [-0.5, 0.5), v down"}};
  j["stereo"] = s.sensor.stereo ? nlohmann::json{{"baseline_m", s.sensor.stereo->baseline},
                                                 {"right_camera", "T_cam0_cam1 = [I | (baseline, 0, 0)]"}}
                                : nlohmann::json(nullptr);
  j["imu_samples"] = out.imu_samples;
  if (o.format == DatasetFormat::TumRgbd) j["depth_clipped_pixels"] = out.depth_clipped;
  j["slambot_truth"] = {{"truth_cam.tum", "T_wc of the (left) camera in slambot's world at every frame, slambot time: "
                                          "the reference of `slambot eval`"},
                        {"truth_objects.csv", "moving objects' planar states per frame (x, y, yaw, vx, vy, yaw_rate)"}};
  j["notes"] = out.notes;
  writeFileAtomic(dir.file("export.json"), j.dump(2) + "\n");
  dir.commit();
  return out;
}

}  // namespace sim
