// The KITTI visual-inertial course data loader (sim/vislam): small archives of the real layout
// written here in both key generations, each check of the loader refusing a broken one, and
// the two real files of shared/external/vislam compared with what numpy reads from them.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "sim/io/npz.hpp"
#include "sim/vislam/vislam_dataset.hpp"
#include "slam/geometry/so3.hpp"
#include "tests/support/command.hpp"
#include "tests/support/npz_writer.hpp"

namespace fs = std::filesystem;
using namespace slambot_test;

namespace {

const fs::path kVislam = fs::path(SLAMBOT_SOURCE_DIR "/../shared/external/vislam");

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_vislam_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

constexpr std::size_t kT = 3, kM = 4;

// features(r, m, k): feature 1 unobserved at frame 0, feature 3 never observed, feature 2 at
// frame 2 with uL < uR (negative disparity), feature 0 at frame 1 with zero disparity.
std::vector<double> features() {
  std::vector<double> f(4 * kM * kT);
  for (std::size_t r = 0; r < 4; ++r)
    for (std::size_t m = 0; m < kM; ++m)
      for (std::size_t k = 0; k < kT; ++k) {
        double v = 100.0 * (m + 1) + 10.0 * k + r + 0.5;
        if (r == 2) v -= 20.0;  // uR = uL - 20: positive disparity
        if ((m == 1 && k == 0) || m == 3) v = -1;
        f[(r * kM + m) * kT + k] = v;
      }
  f[(2 * kM + 2) * kT + 2] = f[(0 * kM + 2) * kT + 2] + 3.0;  // uR > uL
  f[(2 * kM + 0) * kT + 1] = f[(0 * kM + 0) * kT + 1];        // uR = uL
  return f;
}

slam::SE3 extrinsic() {
  slam::SE3 X;
  X.R = slam::so3Exp(slam::Vec3(0.3, -1.2, 0.7));
  X.t = slam::Vec3(1.14, -0.31, 0.73);
  return X;
}

std::vector<double> rowMajor(const Eigen::Matrix4d& M) {
  std::vector<double> v;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) v.push_back(M(i, j));
  return v;
}

// The members of a good archive of generation `keys`, by key; Fortran order where the real
// files have it.
std::map<std::string, std::string> goodMembers(sim::VislamKeys keys) {
  const bool gen03 = keys == sim::VislamKeys::ImuTCam;
  std::map<std::string, std::string> m;
  m["time_stamps"] = npy("<f8", false, {1, kT}, {1317384000.25, 1317384000.35, 1317384000.45});
  m["features"] = npy("<f8", false, {4, kM, kT}, features());
  m["linear_velocity"] = npy("<f8", true, {3, kT}, {1, 2, 3, 4, 5, 6, 7, 8, 9});
  m[gen03 ? "angular_velocity" : "rotational_velocity"] = npy("<f8", true, {3, kT}, {.1, .2, .3, .4, .5, .6, .7, .8, .9});
  m["K"] = npy("<f8", false, {3, 3}, {707.0912, 0, 601.8873, 0, 707.0912, 183.1104, 0, 0, 1});
  m["b"] = npy("<f8", false, {}, {0.5371506532679237});
  m[gen03 ? "imu_T_cam" : "cam_T_imu"] = npy("<f8", !gen03, {4, 4}, rowMajor(extrinsic().matrix()));
  return m;
}

fs::path write(const fs::path& dir, const std::string& file, const std::map<std::string, std::string>& members) {
  std::vector<ZipMember> z;
  for (const auto& [key, bytes] : members) z.push_back({key + ".npy", bytes, key != "b"});
  writeZip(dir / file, z);
  return dir / file;
}

std::string loadError(const fs::path& p) {
  try {
    sim::loadVislamNpz(p.string());
  } catch (const sim::NpzError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("vislam: both key generations of the course layout load", "[unit][vislam]") {
  const fs::path dir = tempDir("good");
  for (sim::VislamKeys keys : {sim::VislamKeys::ImuTCam, sim::VislamKeys::CamTImu}) {
    INFO(sim::vislamKeysName(keys));
    const sim::VislamDataset d = sim::loadVislamNpz(write(dir, "good.npz", goodMembers(keys)).string());
    CHECK(d.keys == keys);
    REQUIRE(d.size() == kT);
    CHECK(d.t[1] == 1317384000.35);
    CHECK(d.num_features == static_cast<int>(kM));
    CHECK(d.fx == 707.0912);
    CHECK(d.fy == 707.0912);
    CHECK(d.cx == 601.8873);
    CHECK(d.cy == 183.1104);
    CHECK(d.baseline == 0.5371506532679237);
    // Velocity of frame k is column k of the 3xT matrix.
    CHECK(d.v_b[1] == Eigen::Vector3d(2, 5, 8));
    CHECK(d.w_b[2] == Eigen::Vector3d(.3, .6, .9));
    const slam::SE3 X = extrinsic();
    if (keys == sim::VislamKeys::ImuTCam) {
      CHECK(d.T_imu_cam.R == X.R);
      CHECK(d.T_imu_cam.t == X.t);
    } else {
      // cam_T_imu inverted: R^T and -R^T t.
      CHECK((d.T_imu_cam.R - X.R.transpose()).cwiseAbs().maxCoeff() < 1e-15);
      CHECK((d.T_imu_cam.t + X.R.transpose() * X.t).cwiseAbs().maxCoeff() < 1e-15);
    }
    // Frames: 0 sees features 0 and 2, 1 and 2 see 0, 1, 2; feature 3 never.
    REQUIRE(d.frames.size() == kT);
    REQUIRE(d.frames[0].size() == 2);
    CHECK(d.frames[0][0].id == 0);
    CHECK(d.frames[0][1].id == 2);
    REQUIRE(d.frames[2].size() == 3);
    CHECK(d.frames[2][1].id == 1);
    CHECK(d.frames[2][1].z == Eigen::Vector4d(220.5, 221.5, 202.5, 223.5));
    CHECK(d.frames[2][1].sigma == 1.0);
    CHECK(d.summary.observations == 8);
    CHECK(d.summary.min_observed == 2);
    CHECK(d.summary.max_observed == 3);
    CHECK(d.summary.nonpositive_disparity == 2);
  }
  fs::remove_all(dir);
}

TEST_CASE("vislam: each check of the loader refuses a broken archive, naming file and member", "[unit][vislam]") {
  const fs::path dir = tempDir("bad");
  const auto errorWith = [&](const std::string& file, auto&& change) {
    auto m = goodMembers(sim::VislamKeys::CamTImu);
    change(m);
    const fs::path p = write(dir, file, m);
    return loadError(p);
  };
  const auto starts = [&](const std::string& e, const std::string& file, const std::string& member) {
    INFO(e);
    CHECK(e.rfind((dir / file).string() + ": member '" + member + "': ", 0) == 0);
  };
  std::string e;

  e = errorWith("times.npz", [](auto& m) { m["time_stamps"] = npy("<f8", false, {1, kT}, {10.0, 10.1, 10.1}); });
  starts(e, "times.npz", "time_stamps.npy");
  CHECK(e.find("not strictly increasing: frame 2 has t = 10.1 after 10.1 at frame 1") != std::string::npos);
  e = errorWith("times_shape.npz", [](auto& m) { m["time_stamps"] = npy("<f8", false, {kT}, {1, 2, 3}); });
  starts(e, "times_shape.npz", "time_stamps.npy");
  e = errorWith("k.npz", [](auto& m) { m["K"] = npy("<f8", false, {3, 3}, {700, 0.5, 600, 0, 700, 180, 0, 0, 1}); });
  starts(e, "k.npz", "K.npy");
  CHECK(e.find("not a pinhole matrix") != std::string::npos);
  e = errorWith("b.npz", [](auto& m) { m["b"] = npy("<f8", false, {}, {-0.5}); });
  starts(e, "b.npz", "b.npy");
  CHECK(e.find("baseline -0.5, expected > 0") != std::string::npos);
  e = errorWith("rot.npz", [](auto& m) {
    Eigen::Matrix4d M = extrinsic().matrix();
    M(0, 0) += 1e-5;
    m["cam_T_imu"] = npy("<f8", true, {4, 4}, rowMajor(M));
  });
  starts(e, "rot.npz", "cam_T_imu.npy");
  CHECK(e.find("not orthonormal") != std::string::npos);
  e = errorWith("reflect.npz", [](auto& m) {
    Eigen::Matrix4d M = extrinsic().matrix();
    M.row(0) *= -1;
    M(0, 3) *= -1;
    m["cam_T_imu"] = npy("<f8", true, {4, 4}, rowMajor(M));
  });
  starts(e, "reflect.npz", "cam_T_imu.npy");
  e = errorWith("lastrow.npz", [](auto& m) {
    Eigen::Matrix4d M = extrinsic().matrix();
    M(3, 1) = 0.001;
    m["cam_T_imu"] = npy("<f8", true, {4, 4}, rowMajor(M));
  });
  starts(e, "lastrow.npz", "cam_T_imu.npy");
  CHECK(e.find("last row is 0 0.001 0 1, expected 0 0 0 1") != std::string::npos);
  e = errorWith("mixed.npz", [](auto& m) {
    m["angular_velocity"] = m["rotational_velocity"];
    m.erase("rotational_velocity");
  });
  starts(e, "mixed.npz", "angular_velocity.npy");
  CHECK(e.find("different key sets") != std::string::npos);
  e = errorWith("both.npz", [](auto& m) { m["imu_T_cam"] = m["cam_T_imu"]; });
  starts(e, "both.npz", "imu_T_cam.npy");
  e = errorWith("noext.npz", [](auto& m) { m.erase("cam_T_imu"); });
  starts(e, "noext.npz", "imu_T_cam.npy");
  CHECK(e.find("no 'cam_T_imu.npy' either") != std::string::npos);
  e = errorWith("nolin.npz", [](auto& m) { m.erase("linear_velocity"); });
  starts(e, "nolin.npz", "linear_velocity.npy");
  CHECK(e.find("missing (the archive has: K, b, cam_T_imu, features, rotational_velocity, time_stamps)") != std::string::npos);
  e = errorWith("vel.npz", [](auto& m) { m["linear_velocity"] = npy("<f8", true, {3, 2}, {1, 2, 3, 4, 5, 6}); });
  starts(e, "vel.npz", "linear_velocity.npy");
  CHECK(e.find("shape (3, 2), expected (3, 3)") != std::string::npos);
  e = errorWith("feat.npz", [](auto& m) { m["features"] = npy("<f8", false, {4, kM, 2}, std::vector<double>(4 * kM * 2, 1.0)); });
  starts(e, "feat.npz", "features.npy");
  e = errorWith("partial.npz", [](auto& m) {
    std::vector<double> f = features();
    f[(1 * kM + 2) * kT + 1] = -1;  // vL of feature 2 at frame 1
    m["features"] = npy("<f8", false, {4, kM, kT}, f);
  });
  starts(e, "partial.npz", "features.npy");
  CHECK(e.find("feature 2 at frame 1 is -1 in some but not all") != std::string::npos);
  e = errorWith("nan.npz", [](auto& m) {
    std::vector<double> f = features();
    f[5] = std::nan("");
    m["features"] = npy("<f8", false, {4, kM, kT}, f);
  });
  starts(e, "nan.npz", "features.npy");
  CHECK(e.find("element 5 (C order) is not finite") != std::string::npos);
  fs::remove_all(dir);
}

namespace {

// What numpy reads from a real file, as exact decimal reprs (see the script).
struct NumpyReference {
  std::string ext_key;
  std::vector<double> v;
};

NumpyReference numpyReference(const fs::path& npz) {
  const fs::path script = fs::temp_directory_path() / ("slambot_vislam_ref_" + std::to_string(::getpid()) + ".py");
  {
    std::ofstream s(script);
    s << "import sys\n"
         "import numpy as np\n"
         "d = np.load(sys.argv[1])\n"
         "F = d['features']; T = F.shape[2]\n"
         "obs = ~(F == -1).all(axis=0)\n"
         "k = T // 2\n"
         "m = int(np.nonzero(obs[:, k])[0][1])\n"
         "ext = 'imu_T_cam' if 'imu_T_cam' in d.files else 'cam_T_imu'\n"
         "X = d[ext].copy()\n"
         "if ext == 'cam_T_imu':\n"
         "    C = d['cam_T_imu']; X = np.eye(4); X[:3, :3] = C[:3, :3].T; X[:3, 3] = -C[:3, :3].T @ C[:3, 3]\n"
         "ang = d['angular_velocity'] if 'angular_velocity' in d.files else d['rotational_velocity']\n"
         "c = obs.sum(axis=0)\n"
         "vals = [T, F.shape[1], k, m] + list(F[:, m, k])\n"
         "vals += [c.min(), c.max(), obs.sum(), (obs & (F[0] - F[2] <= 0)).sum()]\n"
         "vals += list(d['K'].ravel()) + [d['b']] + list(d['linear_velocity'][:, 7]) + list(ang[:, 7])\n"
         "vals += list(X.ravel()) + [d['time_stamps'][0, 0], d['time_stamps'][0, -1]]\n"
         "print(ext, ' '.join(repr(float(v)) for v in vals))\n";
  }
  const CommandResult r = runShell("/usr/bin/python3 " + script.string() + " " + npz.string());
  fs::remove(script);
  INFO(r.out);
  REQUIRE(r.code == 0);
  NumpyReference ref;
  std::istringstream in(r.out);
  in >> ref.ext_key;
  double x;
  while (in >> x) ref.v.push_back(x);
  REQUIRE(ref.v.size() == 4 + 4 + 4 + 9 + 1 + 3 + 3 + 16 + 2);
  return ref;
}

void compareWithNumpy(const fs::path& npz, sim::VislamKeys keys) {
  const sim::VislamDataset d = sim::loadVislamNpz(npz.string());
  const NumpyReference ref = numpyReference(npz);
  const std::vector<double>& v = ref.v;
  CHECK(d.keys == keys);
  CHECK(ref.ext_key == (keys == sim::VislamKeys::ImuTCam ? "imu_T_cam" : "cam_T_imu"));
  REQUIRE(d.size() == static_cast<std::size_t>(v[0]));
  CHECK(d.num_features == static_cast<int>(v[1]));
  // The second observed feature of the middle frame, all four coordinates exactly.
  const std::size_t k = static_cast<std::size_t>(v[2]);
  const int m = static_cast<int>(v[3]);
  REQUIRE(d.frames[k].size() >= 2);
  CHECK(d.frames[k][1].id == m);
  CHECK(d.frames[k][1].z == Eigen::Vector4d(v[4], v[5], v[6], v[7]));
  CHECK(d.summary.min_observed == static_cast<int>(v[8]));
  CHECK(d.summary.max_observed == static_cast<int>(v[9]));
  CHECK(d.summary.observations == static_cast<std::size_t>(v[10]));
  CHECK(d.summary.nonpositive_disparity == static_cast<std::size_t>(v[11]));
  CHECK(d.fx == v[12]);
  CHECK(d.cx == v[14]);
  CHECK(d.fy == v[16]);
  CHECK(d.cy == v[17]);
  CHECK(d.baseline == v[21]);
  CHECK(d.v_b[7] == Eigen::Vector3d(v[22], v[23], v[24]));
  CHECK(d.w_b[7] == Eigen::Vector3d(v[25], v[26], v[27]));
  // cam_T_imu is inverted as a rigid transform, (R^T, -R^T t), by numpy as by the loader. (Its
  // rotation is orthonormal only to 1.4e-7, so numpy's general 4x4 inverse differs by that.)
  const Eigen::Matrix4d X = d.T_imu_cam.matrix();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      INFO("T_imu_cam(" << i << ", " << j << ")");
      if (keys == sim::VislamKeys::ImuTCam) CHECK(X(i, j) == v[28 + 4 * i + j]);
      else CHECK(std::abs(X(i, j) - v[28 + 4 * i + j]) < 1e-14);
    }
  CHECK(d.t.front() == v[44]);
  CHECK(d.t.back() == v[45]);
}

}  // namespace

TEST_CASE("vislam: 03.npz (KITTI-360) as numpy reads it, and the README's figures", "[vislam][data]") {
  if (!fs::exists(kVislam / "03.npz")) {
    WARN("shared/external/vislam not found beside the checkout; test not run");
    return;
  }
  compareWithNumpy(kVislam / "03.npz", sim::VislamKeys::ImuTCam);
  const sim::VislamDataset d = sim::loadVislamNpz((kVislam / "03.npz").string());
  CHECK(d.size() == 1010);
  CHECK(d.num_features == 5105);
  CHECK(d.summary.min_observed == 17);
  CHECK(d.summary.max_observed == 129);
  CHECK(std::abs(d.fx - 552.554) < 5e-4);
  CHECK(std::abs(d.fy - 552.554) < 5e-4);
  CHECK(std::abs(d.cx - 682.049) < 5e-4);
  CHECK(std::abs(d.cy - 238.770) < 5e-4);
  CHECK(std::abs(d.baseline - 0.6) < 5e-2);
  CHECK(std::abs(d.t.back() - d.t.front() - 105.6) < 0.05);
  CHECK(d.summary.nonpositive_disparity > 0);  // "Some disparities are negative"
}

TEST_CASE("vislam: 0027.npz (KITTI raw) as numpy reads it, and the README's figures", "[vislam][data]") {
  if (!fs::exists(kVislam / "0027.npz")) {
    WARN("shared/external/vislam not found beside the checkout; test not run");
    return;
  }
  compareWithNumpy(kVislam / "0027.npz", sim::VislamKeys::CamTImu);
  const sim::VislamDataset d = sim::loadVislamNpz((kVislam / "0027.npz").string());
  CHECK(d.size() == 1106);
  CHECK(d.num_features == 3950);
  CHECK(std::abs(d.fx - 707.09) < 5e-3);
  CHECK(std::abs(d.baseline - 0.537) < 5e-4);
}

TEST_CASE("vislam: the 3-frame cuts of the real files in the fuzz corpus load", "[unit][vislam]") {
  // Made with numpy from the real archives (frames 0-2, the first 10 features seen in frame 0),
  // keeping their key names, dtypes and orders.
  const fs::path corpus = fs::path(SLAMBOT_SOURCE_DIR) / "tests/fuzz/npz";
  const sim::VislamDataset a = sim::loadVislamNpz((corpus / "kitti0027_cut_cam_T_imu.npz").string());
  CHECK(a.keys == sim::VislamKeys::CamTImu);
  CHECK(a.size() == 3);
  CHECK(a.num_features == 10);
  CHECK(a.frames[0].size() == 10);
  CHECK(a.frames[0][0].z[0] == Approx(184.88903809).margin(1e-8));
  const sim::VislamDataset b = sim::loadVislamNpz((corpus / "kitti360_03_cut_imu_T_cam.npz").string());
  CHECK(b.keys == sim::VislamKeys::ImuTCam);
  CHECK(b.frames[0].size() == 10);
  CHECK(std::abs(b.baseline - 0.6) < 1e-12);
}
