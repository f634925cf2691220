// `slambot export` read back as another system would: the files through OpenCV and yaml-cpp
// and the formats' documented column layouts (not slambot's readers), the truth compared with
// a fresh simulation of the same scenario and run, the images with a fresh render.
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "render/gl/gl_renderer.hpp"
#include "sim/export/dataset_export.hpp"
#include "sim/image_sensor.hpp"
#include "sim/output_dir.hpp"
#include "sim/render_output.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_export_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

sim::Scenario load(const std::string& file, std::vector<std::string> overrides = {}) {
  sim::LoadResult r = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  for (const auto& e : r.errors) FAIL(sim::formatDiagnostic(e));
  return *r.scenario;
}

/// Rows of a file split at `sep`, lines starting with '#' skipped.
std::vector<std::vector<std::string>> rows(const fs::path& p, char sep) {
  std::ifstream in(p);
  REQUIRE(in.good());
  std::vector<std::vector<std::string>> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    if (sep == ' ') {
      std::istringstream ss(line);
      std::string c;
      while (ss >> c) cells.push_back(c);
    } else {
      std::stringstream ss(line);
      std::string c;
      while (std::getline(ss, c, sep)) cells.push_back(c);
    }
    out.push_back(cells);
  }
  return out;
}

Eigen::Matrix4d yamlMatrix(const YAML::Node& n) {
  REQUIRE(n["rows"].as<int>() == 4);
  REQUIRE(n["cols"].as<int>() == 4);
  const auto d = n["data"].as<std::vector<double>>();
  REQUIRE(d.size() == 16);
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = d[i];
  return M;
}

Eigen::Matrix4d poseMatrix(const slam::SE3& T) { return T.matrix(); }

/// The true camera poses and the IMU readings (inertial output) of run 0, frames [0, end).
struct Truth {
  std::vector<double> t;
  std::vector<slam::SE3> T_wc;
  std::vector<sim::ImuReading> imu;
};

Truth simulate(sim::Scenario s, int end) {
  for (sim::ImuConfig& imu : s.imus) imu.output = sim::ImuConfig::Output::Inertial;
  sim::Simulation sim(s, 0);
  Truth tr;
  while (sim.nextIndex() < end) {
    const sim::SimFrame& f = sim.step();
    tr.t.push_back(f.t);
    tr.T_wc.push_back(f.camera.T_wc);
    for (const sim::ImuReading& r : f.imu) tr.imu.push_back(r);
  }
  return tr;
}

/// The grey (and colour) image of camera T_wc at frame `index`, rendered afresh.
render::RenderedImage renderAt(const sim::Scenario& s, int index, const slam::SE3& T_wc_offset) {
  sim::Simulation sim(s, 0);
  render::GlRenderer renderer(s.camera.intrinsics, sim.world().staticSolids(), sim::rendererOptions(s));
  render::RenderedImage img;
  while (sim.nextIndex() <= index) {
    const sim::SimFrame& f = sim.step();
    if (f.index == index)
      renderer.render(sim.world().scene(s.camera.intrinsics, compose(f.camera.T_wc, T_wc_offset)), &img);
  }
  return img;
}

cv::Mat greyMat(const render::RenderedImage& img) {
  const slam::GrayImage g = sim::greyFromRgb(img);
  return cv::Mat(g.height, g.width, CV_8UC1, const_cast<std::uint8_t*>(g.pixels.data())).clone();
}

bool sameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::countNonZero(a != b) == 0;
}

slam::SE3 baselineOffset(const sim::Scenario& s) {
  slam::SE3 T = slam::SE3::Identity();
  T.t.x() = s.sensor.stereo->baseline;
  return T;
}

void checkEuroc(const std::string& scenario_file, int frames) {
  const sim::Scenario s = load(scenario_file);
  REQUIRE(s.sensor.stereo);
  REQUIRE_FALSE(s.imus.empty());
  const fs::path out = scratch("euroc_" + s.name);
  sim::ExportOptions o;
  o.out = out.string();
  o.format = sim::DatasetFormat::Euroc;
  o.end = frames;
  const sim::ExportOutcome r = sim::exportDataset(s, o);
  CHECK(r.frames == frames);
  CHECK(r.stereo);
  const Truth truth = simulate(s, frames);
  const slam::Pinhole& K = s.camera.intrinsics;

  // Cameras: data.csv (timestamp [ns], file name), PNGs OpenCV reads as 8-bit grey, sensor.yaml.
  std::map<std::string, Eigen::Matrix4d> T_BS;
  for (const std::string cam : {"cam0", "cam1"}) {
    INFO(cam);
    const auto lines = rows(out / "mav0" / cam / "data.csv", ',');
    REQUIRE(lines.size() == static_cast<std::size_t>(frames));
    for (int k = 0; k < frames; ++k) {
      REQUIRE(lines[k].size() == 2);
      CHECK(std::stoll(lines[k][0]) == std::llround(truth.t[k] * 1e9));
      const cv::Mat img = cv::imread((out / "mav0" / cam / "data" / lines[k][1]).string(), cv::IMREAD_UNCHANGED);
      REQUIRE_FALSE(img.empty());
      CHECK(img.type() == CV_8UC1);
      CHECK(img.cols == K.width);
      CHECK(img.rows == K.height);
    }
    const YAML::Node y = YAML::LoadFile((out / "mav0" / cam / "sensor.yaml").string());
    CHECK(y["sensor_type"].as<std::string>() == "camera");
    CHECK(y["camera_model"].as<std::string>() == "pinhole");
    const auto in = y["intrinsics"].as<std::vector<double>>();
    REQUIRE(in.size() == 4);
    CHECK(in[0] == K.fx);
    CHECK(in[1] == K.fy);
    CHECK(in[2] == K.cx);
    CHECK(in[3] == K.cy);
    CHECK(y["resolution"].as<std::vector<int>>() == std::vector<int>{K.width, K.height});
    CHECK(y["rate_hz"].as<double>() == s.camera.frame_rate);
    T_BS[cam] = yamlMatrix(y["T_BS"]);
  }
  // The right camera sits `baseline` along the left one's x axis.
  CHECK((T_BS["cam0"].inverse() * T_BS["cam1"] - poseMatrix(baselineOffset(s))).norm() < 1e-12);

  // Images: frame 1 of both cameras equals a fresh render at the true poses.
  {
    const auto lines0 = rows(out / "mav0/cam0/data.csv", ',');
    CHECK(sameImage(cv::imread((out / "mav0/cam0/data" / lines0[1][1]).string(), cv::IMREAD_UNCHANGED),
                    greyMat(renderAt(s, 1, slam::SE3::Identity()))));
    CHECK(sameImage(cv::imread((out / "mav0/cam1/data" / lines0[1][1]).string(), cv::IMREAD_UNCHANGED),
                    greyMat(renderAt(s, 1, baselineOffset(s)))));
  }

  // IMU: 7 columns (ns, gyro xyz, accel xyz) at the IMU's rate, the simulation's readings.
  const sim::ImuConfig& imu = s.imus.front();
  const YAML::Node iy = YAML::LoadFile((out / "mav0/imu0/sensor.yaml").string());
  CHECK(iy["rate_hz"].as<double>() == imu.rate_hz);
  CHECK(iy["gyroscope_noise_density"].as<double>() == imu.gyro_noise_density);
  CHECK(iy["accelerometer_random_walk"].as<double>() == imu.accel_random_walk);
  CHECK((yamlMatrix(iy["T_BS"]) - Eigen::Matrix4d::Identity()).norm() == 0.0);
  const auto imu_rows = rows(out / "mav0/imu0/data.csv", ',');
  std::vector<const sim::ImuReading*> expected;
  for (const sim::ImuReading& rd : truth.imu)
    if (rd.sensor == imu.id) expected.push_back(&rd);
  REQUIRE(imu_rows.size() == expected.size());
  REQUIRE(imu_rows.size() >= static_cast<std::size_t>((frames - 1) / s.camera.frame_rate * imu.rate_hz));
  CHECK(r.imu_samples == static_cast<std::int64_t>(imu_rows.size()));
  for (std::size_t j = 0; j < imu_rows.size(); ++j) {
    REQUIRE(imu_rows[j].size() == 7);
    const slam::ImuSample& m = expected[j]->sample;
    CHECK(std::stoll(imu_rows[j][0]) == std::llround(m.t * 1e9));
    for (int a = 0; a < 3; ++a) {
      CHECK(std::stod(imu_rows[j][1 + a]) == m.gyro_b[a]);
      CHECK(std::stod(imu_rows[j][4 + a]) == m.accel_b[a]);
    }
  }

  // Ground truth: the body (= IMU) pose at every IMU sample, q in w x y z order; composed with
  // cam0's T_BS it is the true camera pose at every frame whose time is a sample's.
  const auto gt = rows(out / "mav0/state_groundtruth_estimate0/data.csv", ',');
  REQUIRE(gt.size() == imu_rows.size());
  int frames_checked = 0;
  for (const auto& g : gt) {
    REQUIRE(g.size() == 17);
    const long long ns = std::stoll(g[0]);
    Eigen::Quaterniond q(std::stod(g[4]), std::stod(g[5]), std::stod(g[6]), std::stod(g[7]));
    CHECK(std::abs(q.norm() - 1.0) < 1e-12);
    Eigen::Matrix4d T_WB = Eigen::Matrix4d::Identity();
    T_WB.topLeftCorner<3, 3>() = q.toRotationMatrix();
    T_WB.topRightCorner<3, 1>() = Eigen::Vector3d(std::stod(g[1]), std::stod(g[2]), std::stod(g[3]));
    for (int k = 0; k < frames; ++k)
      if (std::llround(truth.t[k] * 1e9) == ns) {
        INFO("frame " << k);
        CHECK((T_WB * T_BS["cam0"] - poseMatrix(truth.T_wc[k])).norm() < 1e-9);
        ++frames_checked;
      }
  }
  CHECK(frames_checked >= 2);
  fs::remove_all(out);
}

}  // namespace

TEST_CASE("a hand-held stereo-inertial scene exported as EuRoC reads back with its calibration, IMU and body truth",
          "[export]") {
  checkEuroc("vislam_room.yaml", 7);  // 30 Hz frames, 200 Hz IMU: frames 0, 3, 6 fall on samples
}

TEST_CASE("a vehicle scene exported as EuRoC reads back with its calibration, IMU and body truth", "[export]") {
  checkEuroc("vislam_loop.yaml", 4);
}

TEST_CASE("a stereo scene exported as KITTI odometry: calib P0-P3, camera-0 poses from the first frame, images",
          "[export]") {
  const sim::Scenario s = load("vislam_loop.yaml");
  const fs::path out = scratch("kitti");
  sim::ExportOptions o;
  o.out = out.string();
  o.format = sim::DatasetFormat::Kitti;
  o.sequence = "07";
  o.first = 2;
  o.end = 6;
  const sim::ExportOutcome r = sim::exportDataset(s, o);
  CHECK(r.frames == 4);
  const Truth truth = simulate(s, 6);
  const fs::path seq = out / "sequences/07";
  const slam::Pinhole& K = s.camera.intrinsics;
  std::map<std::string, std::vector<double>> P;
  for (const auto& row : rows(seq / "calib.txt", ' ')) {
    REQUIRE(row.size() == 13);
    std::vector<double> v;
    for (int i = 1; i < 13; ++i) v.push_back(std::stod(row[i]));
    P[row[0]] = v;
  }
  REQUIRE(P.size() == 5);
  for (const char* name : {"P0:", "P1:", "P2:", "P3:"}) {
    INFO(name);
    CHECK(P[name][0] == Approx(K.fx).epsilon(1e-6));
    CHECK(P[name][2] == Approx(K.cx).epsilon(1e-6));
    CHECK(P[name][5] == Approx(K.fy).epsilon(1e-6));
    CHECK(P[name][6] == Approx(K.cy).epsilon(1e-6));
    CHECK(P[name][10] == 1.0);
  }
  // The right camera's P: t_x = -fx b (KITTI's rectified convention).
  CHECK(P["P1:"][3] == Approx(-K.fx * s.sensor.stereo->baseline).epsilon(1e-6));
  CHECK(P["P0:"][3] == 0.0);
  const auto times = rows(seq / "times.txt", ' ');
  REQUIRE(times.size() == 4);
  const auto poses = rows(out / "poses/07.txt", ' ');
  REQUIRE(poses.size() == 4);
  const slam::SE3 T_w_first = truth.T_wc[2];
  for (int k = 0; k < 4; ++k) {
    INFO("frame " << k);
    CHECK(std::stod(times[k][0]) == Approx(truth.t[2 + k] - truth.t[2]).margin(1e-6));
    REQUIRE(poses[k].size() == 12);
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    for (int i = 0; i < 12; ++i) M(i / 4, i % 4) = std::stod(poses[k][i]);
    CHECK((M - (T_w_first.matrix().inverse() * truth.T_wc[2 + k].matrix())).norm() < 1e-9);
    char name[16];
    std::snprintf(name, sizeof name, "%06d.png", k);
    for (const char* folder : {"image_0", "image_1", "image_2", "image_3"}) {
      const cv::Mat img = cv::imread((seq / folder / name).string(), cv::IMREAD_UNCHANGED);
      REQUIRE_FALSE(img.empty());
      CHECK(img.type() == (folder[6] < '2' ? CV_8UC1 : CV_8UC3));
      CHECK(img.cols == K.width);
      CHECK(img.rows == K.height);
    }
  }
  fs::remove_all(out);
}

TEST_CASE("a scene exported as TUM RGB-D: colour, depth at 5000 per metre, lists and camera ground truth",
          "[export]") {
  const sim::Scenario s = load("room_walkers.yaml");
  const fs::path out = scratch("tum");
  sim::ExportOptions o;
  o.out = out.string();
  o.format = sim::DatasetFormat::TumRgbd;
  o.end = 3;
  sim::exportDataset(s, o);
  const Truth truth = simulate(s, 3);
  const auto rgb = rows(out / "rgb.txt", ' '), depth = rows(out / "depth.txt", ' ');
  const auto gt = rows(out / "groundtruth.txt", ' ');
  REQUIRE(rgb.size() == 3);
  REQUIRE(depth.size() == 3);
  REQUIRE(gt.size() == 3);
  for (int k = 0; k < 3; ++k) {
    INFO("frame " << k);
    CHECK(std::stod(rgb[k][0]) == Approx(truth.t[k]).margin(1e-6));
    CHECK(rgb[k][0] == depth[k][0]);
    const cv::Mat c = cv::imread((out / rgb[k][1]).string(), cv::IMREAD_UNCHANGED);
    const cv::Mat d = cv::imread((out / depth[k][1]).string(), cv::IMREAD_UNCHANGED);
    CHECK(c.type() == CV_8UC3);
    CHECK(d.type() == CV_16UC1);
    REQUIRE(gt[k].size() == 8);
    const Eigen::Quaterniond q(std::stod(gt[k][7]), std::stod(gt[k][4]), std::stod(gt[k][5]), std::stod(gt[k][6]));
    CHECK((q.toRotationMatrix() - truth.T_wc[k].R).norm() < 1e-12);
    CHECK((Eigen::Vector3d(std::stod(gt[k][1]), std::stod(gt[k][2]), std::stod(gt[k][3])) - truth.T_wc[k].t).norm() <
          1e-12);
  }
  // Depth of frame 2 against a fresh render: 1/5000 m quantisation, 0 where there is no surface.
  const render::RenderedImage img = renderAt(s, 2, slam::SE3::Identity());
  const cv::Mat d = cv::imread((out / depth[2][1]).string(), cv::IMREAD_UNCHANGED);
  int compared = 0;
  for (int v = 0; v < img.height; v += 7)
    for (int u = 0; u < img.width; u += 7) {
      const double z = img.depth_m[img.index(u, v)];
      const std::uint16_t e = d.at<std::uint16_t>(v, u);
      if (!std::isfinite(z)) {
        CHECK(e == 0);
        continue;
      }
      CHECK(std::abs(e / 5000.0 - z) <= 0.5 / 5000.0 + 1e-12);
      ++compared;
    }
  CHECK(compared > 1000);
  // calibration.txt: fx fy cx cy and five zero distortion terms.
  const auto cal = rows(out / "calibration.txt", ' ');
  REQUIRE(cal.size() == 1);
  REQUIRE(cal[0].size() == 9);
  CHECK(std::stod(cal[0][0]) == s.camera.intrinsics.fx);
  CHECK(std::stod(cal[0][3]) == s.camera.intrinsics.cy);
  fs::remove_all(out);
}

TEST_CASE("export refuses an existing folder, a frame range outside the scenario, a bad KITTI sequence and a planar robot scenario, writing nothing",
          "[export]") {
  const sim::Scenario s = load("room_static.yaml", {"duration=0.2"});
  const fs::path out = scratch("refuse");
  sim::ExportOptions o;
  o.out = out.string();
  o.format = sim::DatasetFormat::Kitti;
  o.end = 100;
  CHECK_THROWS_WITH(sim::exportDataset(s, o), Catch::Contains("the scenario has 7 frames"));
  CHECK_FALSE(fs::exists(out));
  o.end = -1;
  o.sequence = "7";
  CHECK_THROWS_WITH(sim::exportDataset(s, o), Catch::Contains("expected two digits"));
  CHECK_FALSE(fs::exists(out));
  // A planar robot scenario has no camera to export (nor to render).
  o.sequence = "00";
  CHECK_THROWS_WITH(sim::exportDataset(load("huang_circles.yaml"), o), Catch::Contains("planar robot scenario"));
  CHECK_FALSE(fs::exists(out));
  sim::RenderOutputOptions ro;
  ro.out = out.string();
  CHECK_THROWS_WITH(sim::writeRenderDirectory(load("huang_circles.yaml"), ro), Catch::Contains("planar robot scenario"));
  CHECK_FALSE(fs::exists(out));
  fs::create_directories(out);
  std::ofstream(out / "mine.txt") << "a user's file\n";
  o.sequence = "00";
  CHECK_THROWS_AS(sim::exportDataset(s, o), sim::OutputRefused);
  CHECK(fs::exists(out / "mine.txt"));
  fs::remove_all(out);
}
