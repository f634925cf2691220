// `slambot vislam` on the KITTI course data: a short cut of 0027.npz (committed in the fuzz
// corpus) runs to its files; bad input is refused by name with exit 2 and nothing written; on
// the real 0027.npz (when shared/external is beside the checkout) VI-SLAM ends nearer KITTI's
// ground truth than dead reckoning on the same velocities, through `slambot eval`.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/command.hpp"

namespace fs = std::filesystem;

namespace {

using Result = slambot_test::CommandResult;
Result run(const std::string& args) { return slambot_test::runSlambot(args); }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_vislam_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

long lines(const fs::path& p) {
  std::ifstream in(p);
  long n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

const std::string kCut = std::string(SLAMBOT_SOURCE_DIR) + "/tests/fuzz/npz/kitti0027_cut_cam_T_imu.npz";
const fs::path kShared = fs::path(SLAMBOT_SOURCE_DIR "/../shared/external/vislam");

double apeRmse(const fs::path& est, const fs::path& json) {
  const Result r = run("eval --ref " + (kShared / "kitti07_poses.txt").string() + " --ref-format kitti_t --est " +
                       est.string() + " --est-format tum --align none --json " + json.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  std::ifstream in(json);
  return nlohmann::json::parse(in)["ape"]["rmse"].get<double>();
}

}  // namespace

TEST_CASE("slambot vislam writes the trajectories, map and metrics of a course dataset", "[cli][vislam]") {
  const fs::path out = scratch("cut");
  Result r = run("vislam " + kCut + " --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("velocity noise from the data") != std::string::npos);
  for (const char* f : {"est_cam.tum", "est_cam.kitti", "dr_cam.tum", "dr_cam.kitti", "est_imu.tum", "metrics.csv",
                        "landmarks.csv", "summary.json", "timing.json"}) {
    INFO(f);
    CHECK(fs::exists(out / f));
  }
  CHECK(lines(out / "est_cam.tum") == 3);
  CHECK(lines(out / "metrics.csv") == 1 + 3);
  std::ifstream in(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  CHECK(j["mode"] == "slam");
  CHECK(j["frames"] == 3);
  CHECK(j["keys"] == "cam_T_imu/rotational_velocity");
  // The first camera is the identity of the KITTI convention.
  std::ifstream kitti(out / "est_cam.kitti");
  double m[12];
  for (double& v : m) kitti >> v;
  const double identity[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  for (int i = 0; i < 12; ++i) CHECK(m[i] == Approx(identity[i]).margin(1e-12));
  // `slambot plot` draws its top view.
  const Result plot = run("plot " + out.string());
  INFO(plot.out);
  CHECK(plot.code == 0);
  CHECK(fs::exists(out / "top_view.png"));
  fs::remove(out / "top_view.png");
  // Same input, same bytes (timing.json aside).
  const fs::path again = scratch("cut_again");
  REQUIRE(run("vislam " + kCut + " --out " + again.string()).code == 0);
  for (const char* f : {"est_cam.tum", "metrics.csv", "landmarks.csv", "summary.json"}) {
    std::ifstream a(out / f), b(again / f);
    const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
    CHECK(sa == sb);
  }
  // Localisation on the map the slam run made.
  const fs::path loc = scratch("cut_localize");
  r = run("vislam " + kCut + " --mode localize --map " + (out / "landmarks.csv").string() + " --out " + loc.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(lines(loc / "est_cam.tum") == 3);
  // A malformed map is named by file, line and column.
  std::ofstream(loc / "bad_map.csv") << "id,x,y,z,p_xx,p_xy,p_xz,p_yy,p_yz,p_zz,first_frame,converged\n3,1,2,x,1,0,0,1,0,1,0,1\n";
  r = run("vislam " + kCut + " --mode localize --map " + (loc / "bad_map.csv").string());
  CHECK(r.code == 2);
  CHECK(r.out.find("bad_map.csv:2: column z") != std::string::npos);
  fs::remove_all(loc);
  fs::remove_all(out);
  fs::remove_all(again);
}

TEST_CASE("slambot vislam refuses bad input by name, exit 2, nothing written", "[cli][vislam]") {
  const fs::path out = scratch("bad");
  Result r = run("vislam /nonexistent/x.npz --out " + out.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("/nonexistent/x.npz") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  r = run("vislam " + kCut + " --mode localize --out " + out.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("needs a known landmark map") != std::string::npos);
  CHECK(r.out.find("--map") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  r = run("vislam " + std::string(SLAMBOT_SOURCE_DIR) + "/tests/fuzz/npz/refusals.npz --out " + out.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("refusals.npz") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  r = run("vislam " + kCut + " --error-form body --out " + out.string());
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find("--error-form body needs --landmarks xyz") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("on KITTI 07 VI-SLAM ends nearer the ground truth than dead reckoning", "[cli][vislam][scenario]") {
  if (!fs::exists(kShared / "0027.npz")) {
    WARN("shared/external/vislam not found beside the checkout; test not run");
    return;
  }
  const fs::path out = scratch("k07");
  const Result r = run("vislam " + (kShared / "0027.npz").string() + " --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  const double slam = apeRmse(out / "est_cam.tum", out / "ape_slam.json");
  const double dr = apeRmse(out / "dr_cam.tum", out / "ape_dr.json");
  INFO("APE RMSE: VI-SLAM " << slam << " m, dead reckoning " << dr << " m");
  CHECK(slam < 0.75 * dr);
  fs::remove_all(out);
}

namespace {

nlohmann::json summaryOf(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace

// 03.npz (KITTI-360): its velocities are forward-left-up while its extrinsic's IMU frame is
// forward-right-down (docs/vislam.md). Measured: 17685 gated observations with the velocities
// as stored, 7892 with them turned into FRD; with the level gyro bias and linear noise 1 also,
// 522 gated and a median frame residual of 5.0 px (32.2 px as stored).
TEST_CASE("on 03.npz the FRD velocities halve the gated observations, and bias and noise bring the residuals near 0027.npz levels",
          "[cli][vislam][scenario]") {
  if (!fs::exists(kShared / "03.npz")) {
    WARN("shared/external/vislam not found beside the checkout; test not run");
    return;
  }
  const std::string file = (kShared / "03.npz").string();
  auto gatedOf = [&](const std::string& options, const fs::path& out) {
    const Result r = run("vislam " + file + " " + options + " --out " + out.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    return summaryOf(out)["rejected"]["gated"].get<int>();
  };
  const fs::path stored = scratch("03_stored"), flu = scratch("03_flu"), tuned = scratch("03_tuned");
  const int g_stored = gatedOf("--velocity-axes stored", stored);
  const int g_flu = gatedOf("", flu);
  const int g_tuned = gatedOf("--gyro-bias level --linear-noise 1", tuned);
  INFO("gated: stored " << g_stored << ", flu " << g_flu << ", flu + level bias + linear noise 1: " << g_tuned);
  CHECK(g_flu < g_stored / 2);
  CHECK(g_tuned < g_flu / 5);
  const nlohmann::json s = summaryOf(tuned);
  CHECK(s["imu_T_cam_velocities"] == "flu");
  CHECK(s["gyro_bias"]["mode"] == "level");
  CHECK(s["gyro_bias"]["rad_per_s"][0].get<double>() == Approx(-0.00988).margin(5e-5));
  CHECK(s["gyro_bias"]["rad_per_s"][2].get<double>() == 0.0);
  const double median = s["residuals"]["median_frame_rms_px"].get<double>();
  CHECK(median < 6.0);
  CHECK(summaryOf(stored)["residuals"]["median_frame_rms_px"].get<double>() > 4.0 * median);
  for (const fs::path& p : {stored, flu, tuned}) fs::remove_all(p);
}

TEST_CASE("slambot vislam refuses a malformed --gyro-bias by name, exit 2, nothing written", "[cli][vislam]") {
  const fs::path out = scratch("bias");
  for (const char* bad : {"1,2", "a,b,c", "1,2,3,4", "0.1,,0.2", "nan,0,0"}) {
    INFO(bad);
    const Result r = run("vislam " + kCut + " --gyro-bias " + bad + " --out " + out.string());
    CHECK(r.code == 2);
    CHECK(r.out.find("--gyro-bias: expected none, level or three numbers") != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  const Result r = run("vislam " + kCut + " --gyro-bias 0.001,-0.002,0 --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(summaryOf(out)["gyro_bias"]["rad_per_s"][1].get<double>() == -0.002);
  fs::remove_all(out);
}
