#include "sim/vislam/vislam_dataset.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sim/io/npz.hpp"

namespace sim {

const char* vislamKeysName(VislamKeys k) {
  return k == VislamKeys::ImuTCam ? "imu_T_cam/angular_velocity" : "cam_T_imu/rotational_velocity";
}

namespace {

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

struct Reader {
  const NpzArchive& npz;

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw NpzError(npz.name() + ": member '" + key + ".npy': " + what);
  }

  NpyArray read(const std::string& key) const {
    if (!npz.hasKey(key)) {
      std::string keys;
      for (const std::string& k : npz.keys()) keys += (keys.empty() ? "" : ", ") + k;
      fail(key, "missing (the archive has: " + (keys.empty() ? std::string("no arrays") : keys) + ")");
    }
    NpyArray a = npz.read(key);
    for (std::size_t i = 0; i < a.data.size(); ++i)
      if (!std::isfinite(a.data[i])) fail(key, "element " + std::to_string(i) + " (C order) is not finite");
    return a;
  }

  void expectShape(const std::string& key, const NpyArray& a, const std::vector<std::size_t>& shape,
                   const std::string& meaning) const {
    if (a.shape != shape)
      fail(key, "shape " + formatShape(a.shape) + ", expected " + formatShape(shape) + " (" + meaning + ")");
  }

  // Exactly one of two keys; returns which (0 or 1).
  int either(const std::string& a, const std::string& b) const {
    const bool ha = npz.hasKey(a), hb = npz.hasKey(b);
    if (ha && hb) fail(a, "both '" + a + "' and '" + b + "' present; expected one of them");
    if (!ha && !hb) {
      std::string keys;
      for (const std::string& k : npz.keys()) keys += (keys.empty() ? "" : ", ") + k;
      fail(a, "missing, and no '" + b + ".npy' either (the archive has: " + keys + ")");
    }
    return ha ? 0 : 1;
  }
};

VislamDataset load(const NpzArchive& npz) {
  const Reader r{npz};
  VislamDataset d;
  d.path = npz.name();

  // The key generation, decided by the extrinsic; the velocity must be of the same one.
  const int ext = r.either("imu_T_cam", "cam_T_imu");
  const int ang = r.either("angular_velocity", "rotational_velocity");
  d.keys = ext == 0 ? VislamKeys::ImuTCam : VislamKeys::CamTImu;
  const std::string ext_key = ext == 0 ? "imu_T_cam" : "cam_T_imu";
  const std::string ang_key = ang == 0 ? "angular_velocity" : "rotational_velocity";
  if (ext != ang)
    r.fail(ang_key, "the archive has '" + ext_key + "' but '" + ang_key +
                        "': the two belong to different key sets (imu_T_cam with angular_velocity, "
                        "cam_T_imu with rotational_velocity)");

  const NpyArray ts = r.read("time_stamps");
  if (ts.shape.size() != 2 || ts.shape[0] != 1 || ts.shape[1] == 0)
    r.fail("time_stamps", "shape " + formatShape(ts.shape) + ", expected (1, T) with T >= 1");
  const std::size_t T = ts.shape[1];
  d.t = ts.data;
  for (std::size_t k = 1; k < T; ++k)
    if (!(d.t[k] > d.t[k - 1]))
      r.fail("time_stamps", "not strictly increasing: frame " + std::to_string(k) + " has t = " + num(d.t[k]) +
                                " after " + num(d.t[k - 1]) + " at frame " + std::to_string(k - 1));

  const NpyArray K = r.read("K");
  r.expectShape("K", K, {3, 3}, "the 3x3 camera matrix");
  if (K.at({0, 1}) != 0 || K.at({1, 0}) != 0 || K.at({2, 0}) != 0 || K.at({2, 1}) != 0 || K.at({2, 2}) != 1 ||
      !(K.at({0, 0}) > 0) || !(K.at({1, 1}) > 0))
    r.fail("K", "not a pinhole matrix [fx 0 cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  d.fx = K.at({0, 0});
  d.fy = K.at({1, 1});
  d.cx = K.at({0, 2});
  d.cy = K.at({1, 2});

  const NpyArray b = r.read("b");
  if (b.size() != 1) r.fail("b", "shape " + formatShape(b.shape) + ", expected a scalar (the baseline)");
  if (!(b.data[0] > 0)) r.fail("b", "baseline " + num(b.data[0]) + ", expected > 0 [m]");
  d.baseline = b.data[0];

  const NpyArray E = r.read(ext_key);
  r.expectShape(ext_key, E, {4, 4}, "a 4x4 rigid transform");
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = E.at({std::size_t(i), std::size_t(j)});
  if (M(3, 0) != 0 || M(3, 1) != 0 || M(3, 2) != 0 || M(3, 3) != 1)
    r.fail(ext_key, "last row is " + num(M(3, 0)) + " " + num(M(3, 1)) + " " + num(M(3, 2)) + " " + num(M(3, 3)) +
                        ", expected 0 0 0 1");
  slam::SE3 X;
  X.R = M.topLeftCorner<3, 3>();
  X.t = M.topRightCorner<3, 1>();
  const double orth = (X.R.transpose() * X.R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(orth <= 1e-6) || !(X.R.determinant() > 0))
    r.fail(ext_key, "the rotation is not orthonormal with determinant +1 to 1e-6 (max |R^T R - I| = " + num(orth) +
                        ", det = " + num(X.R.determinant()) + ")");
  d.T_imu_cam = ext == 0 ? X : slam::inverse(X);

  const NpyArray v = r.read("linear_velocity");
  r.expectShape("linear_velocity", v, {3, T}, "3 x T, T from time_stamps");
  const NpyArray w = r.read(ang_key);
  r.expectShape(ang_key, w, {3, T}, "3 x T, T from time_stamps");
  d.v_b.resize(T);
  d.w_b.resize(T);
  for (std::size_t k = 0; k < T; ++k) {
    d.v_b[k] = Eigen::Vector3d(v.at({0, k}), v.at({1, k}), v.at({2, k}));
    d.w_b[k] = Eigen::Vector3d(w.at({0, k}), w.at({1, k}), w.at({2, k}));
  }

  // Last, the large one: converted to per-frame lists, then freed on return.
  const NpyArray F = r.read("features");
  if (F.shape.size() != 3 || F.shape[0] != 4 || F.shape[2] != T)
    r.fail("features", "shape " + formatShape(F.shape) + ", expected (4, M, " + std::to_string(T) +
                           ") (uL vL uR vR per feature and frame)");
  const std::size_t Mf = F.shape[1];
  if (Mf > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    r.fail("features", std::to_string(Mf) + " features do not fit an int id");
  d.num_features = static_cast<int>(Mf);
  d.frames.resize(T);
  const std::size_t plane = Mf * T;
  // Feature-major, so that the four planes are read in order; each frame's list still comes
  // out in increasing id.
  for (std::size_t m = 0; m < Mf; ++m) {
    for (std::size_t k = 0; k < T; ++k) {
      const std::size_t o = m * T + k;
      const Eigen::Vector4d z(F.data[o], F.data[plane + o], F.data[2 * plane + o], F.data[3 * plane + o]);
      const int unset = static_cast<int>((z.array() == -1.0).count());
      if (unset == 4) continue;
      if (unset != 0)
        r.fail("features", "feature " + std::to_string(m) + " at frame " + std::to_string(k) +
                               " is -1 in some but not all of uL vL uR vR");
      slam::StereoFeature f;
      f.id = static_cast<int>(m);
      f.z = z;
      f.sigma = 1.0;
      d.frames[k].push_back(f);
      if (z[0] - z[2] <= 0) ++d.summary.nonpositive_disparity;
    }
  }
  d.summary.min_observed = std::numeric_limits<int>::max();
  for (const std::vector<slam::StereoFeature>& frame : d.frames) {
    const int n = static_cast<int>(frame.size());
    d.summary.observations += frame.size();
    d.summary.min_observed = std::min(d.summary.min_observed, n);
    d.summary.max_observed = std::max(d.summary.max_observed, n);
  }
  return d;
}

}  // namespace

VislamDataset loadVislamNpz(const std::string& path, NpzLimits limits) { return load(NpzArchive::open(path, limits)); }

VislamDataset loadVislamNpzBytes(std::string bytes, const std::string& name, NpzLimits limits) {
  return load(NpzArchive::fromBytes(std::move(bytes), name, limits));
}

}  // namespace sim
