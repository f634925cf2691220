// Tests of sim/process_motion: the per-frame impulses have the stated density (chi-square and
// z bounds with stated seeds and sizes), the motion integrates exactly like MonoSLAM's
// constant-velocity prediction, its rates are the derivatives of its pose between frames,
// and it is deterministic from its stream.

#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <tuple>
#include <vector>

#include "sim/montecarlo.hpp"
#include "sim/process_motion.hpp"
#include "sim/run_estimate.hpp"
#include "sim/scoring/consistency.hpp"
#include "sim/simulation.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/trajectory.hpp"
#include "slam/geometry/quaternion.hpp"
#include "slam/geometry/so3.hpp"
#include "slam/monoslam/constant_velocity.hpp"
#include "slam/util/rng.hpp"
#include "tests/sim/camera_state_checks.hpp"
#include "tests/slam/matrix_match.hpp"
#include "tests/support/files.hpp"

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

sim::JitterConfig processConfig(double linear_acc, double angular_acc) {
  sim::JitterConfig cfg;
  cfg.type = sim::JitterConfig::Type::ProcessModel;
  cfg.linear_acc = linear_acc;
  cfg.angular_acc = angular_acc;
  return cfg;
}

/// The velocity and rate increments as integrated, recovered from the states at frame times
/// (not from the stored impulses): u_k - u_{k-1} and w_k - w_{k-1}, k = 1..frames-1.
void incrementsFromStates(const sim::ProcessModelMotion& m, int frames, double rate, std::vector<Vector3d>* dv,
                          std::vector<Vector3d>* dw) {
  sim::ProcessMotionSample prev = m.at(0.0);
  for (int k = 1; k < frames; ++k) {
    const sim::ProcessMotionSample s = m.at(k / rate);
    dv->push_back(s.u_c - prev.u_c);
    dw->push_back(s.w - prev.w);
    prev = s;
  }
}

/// Mean square of the normalised values x / sd over all axes: under the model an average of
/// 3 n values of chi2(1).
double meanSquare(const std::vector<Vector3d>& x, double sd) {
  double s = 0.0;
  for (const Vector3d& v : x) s += (v / sd).squaredNorm();
  return s / (3.0 * static_cast<double>(x.size()));
}

}  // namespace

TEST_CASE("process-model motion: impulses have the stated density", "[process_motion][statistical]") {
  // Test size: 60001 frames at 30 Hz (2000 s), 3 axes: 180000 values per kind; seeds 21
  // and 22. Under the model (V, W) / (sigma dt) are independent N(0, 1):
  //  - the mean square over all axes is an average of 180000 chi2(1): two-sided 99.9% band;
  //  - each axis' mean is N(0, 1 / 60000): |z| < 3.29 (99.9%);
  //  - the lag-1 correlation of each axis is ~ N(0, 1 / 60000): |sqrt(n) r| < 3.29.
  // The filter's impulse sd is sigma * dt (slam::impulseCovariance); checked here against it.
  const double rate = 30.0, dt = 1.0 / rate;
  const int frames = 60001;
  const double sigma_a = 0.7, sigma_alpha = 0.3;
  const Eigen::Matrix<double, 6, 6> Q = slam::impulseCovariance({sigma_a, sigma_alpha}, dt);
  const double sd_v = std::sqrt(Q(0, 0)), sd_w = std::sqrt(Q(3, 3));
  const sim::ChiSquareBand band = sim::aneesBand(1, 3 * (frames - 1), 0.999);
  for (std::uint64_t seed : {21u, 22u}) {
    INFO("seed " << seed);
    slam::Rng rng(seed);
    const sim::ProcessModelMotion m(processConfig(sigma_a, sigma_alpha), rate, frames, rng);
    std::vector<Vector3d> dv, dw;
    incrementsFromStates(m, frames, rate, &dv, &dw);
    REQUIRE(dv.size() == static_cast<std::size_t>(frames - 1));
    // The integrated increments are the drawn impulses (to rounding in the velocity sums).
    for (std::size_t k = 0; k < dv.size(); k += 997) {
      CHECK_CLOSE(dv[k], m.linearImpulses()[k], 1e-12);
      CHECK_CLOSE(dw[k], m.angularImpulses()[k], 1e-12);
    }
    for (const auto& [x, sd, what] : {std::make_tuple(&dv, sd_v, "linear"), std::make_tuple(&dw, sd_w, "angular")}) {
      const double ms = meanSquare(*x, sd);
      INFO(what << ": mean square / sd^2 = " << ms << ", band [" << band.lower << ", " << band.upper << "]");
      CHECK(band.contains(ms));
      const double n = static_cast<double>(x->size());
      for (int a = 0; a < 3; ++a) {
        double mean = 0.0, lag = 0.0;
        for (std::size_t k = 0; k < x->size(); ++k) {
          mean += (*x)[k](a) / sd;
          if (k > 0) lag += (*x)[k](a) * (*x)[k - 1](a) / (sd * sd);
        }
        INFO("axis " << a << ": z of the mean " << mean / std::sqrt(n) << ", sqrt(n) r1 " << lag / std::sqrt(n - 1));
        CHECK(std::abs(mean / std::sqrt(n)) < 3.29);
        CHECK(std::abs(lag / std::sqrt(n - 1)) < 3.29);
      }
    }
  }
}

TEST_CASE("process-model motion: the variance of the pose grows as the model's", "[process_motion][statistical]") {
  // Test size: 4000 independent motions (seeds 1000..4999), 31 frames at 30 Hz. Position
  // after n frames: d_n = dt sum_{k<=n} u_k, u_k = sum_{j<=k} V_j, so
  // Var(d_n) = (sigma dt)^2 dt^2 sum_{j=1..n} (n - j + 1)^2 per axis; with n = 30 the sum is
  // 30 31 61 / 6 = 9455. The mean square over 4000 x 3 values is an average of 12000 chi2(1)
  // after normalising: two-sided 99.9% band. Orientation: the rotation vector Log(E_n) has
  // the same variance to first order (angles ~ 1e-3 rad here, so the second-order terms are
  // ~ 1e-6 relative).
  const double rate = 30.0, dt = 1.0 / rate;
  const int n = 30;
  const double sigma = 0.5;
  const double var = (sigma * dt) * (sigma * dt) * dt * dt * (n * (n + 1.0) * (2.0 * n + 1.0) / 6.0);
  double ss_d = 0.0, ss_th = 0.0;
  const int trials = 4000;
  for (int i = 0; i < trials; ++i) {
    slam::Rng rng(1000u + static_cast<std::uint64_t>(i));
    const sim::ProcessModelMotion m(processConfig(sigma, sigma), rate, n + 1, rng);
    const sim::ProcessMotionSample s = m.at(n / rate);
    ss_d += s.d_c.squaredNorm() / var;
    ss_th += slam::so3Log(s.E).squaredNorm() / var;
  }
  const sim::ChiSquareBand band = sim::aneesBand(1, 3 * trials, 0.999);
  INFO("position " << ss_d / (3 * trials) << ", orientation " << ss_th / (3 * trials) << ", band [" << band.lower
                   << ", " << band.upper << "]");
  CHECK(band.contains(ss_d / (3 * trials)));
  CHECK(band.contains(ss_th / (3 * trials)));
}

TEST_CASE("process-model motion integrates like MonoSLAM's constant-velocity prediction", "[process_motion][unit]") {
  // On a static base (any pose) the truth at frame k equals predictConstantVelocity applied
  // to the truth at frame k-1 with the frame's impulse added to v and omega: the filter's
  // model is the truth's. The impulse is drawn in the base camera frame, so in the world
  // frame it is R_b V (same distribution: the covariance is isotropic).
  const double rate = 30.0, dt = 1.0 / rate;
  const int frames = 301;
  slam::Rng rng(5);
  const sim::ProcessModelMotion m(processConfig(0.8, 0.6), rate, frames, rng);
  sim::TrajectoryConfig tc;
  tc.type = sim::TrajectoryConfig::Type::Static;
  tc.start.position = Vector3d(0.3, -1.2, 1.4);
  tc.start.yaw = 1.1;
  tc.start.pitch = -0.3;
  tc.start.roll = 0.2;
  const auto base = sim::makeBaseTrajectory(tc);
  const Matrix3d R_b = base->at(0.0).T_wc.R;

  slam::Vec13 x;
  const sim::CameraState c0 = sim::applyProcessMotion(base->at(0.0), m.at(0.0));
  x.segment<3>(0) = c0.T_wc.t;
  x.segment<4>(3) = slam::rotationToQuat(c0.T_wc.R);
  x.segment<3>(7) = c0.v_w;
  x.segment<3>(10) = c0.omega_c;
  double max_p = 0.0, max_r = 0.0;
  for (int k = 1; k < frames; ++k) {
    x.segment<3>(7) += R_b * m.linearImpulses()[static_cast<std::size_t>(k - 1)];
    x.segment<3>(10) += m.angularImpulses()[static_cast<std::size_t>(k - 1)];
    x = slam::predictConstantVelocity(x, dt);
    const sim::CameraState c = sim::applyProcessMotion(base->at(k / rate), m.at(k / rate));
    const slam::SE3 T = slam::cameraPose(x);
    max_p = std::max(max_p, (T.t - c.T_wc.t).norm());
    max_r = std::max(max_r, slam::so3Log(T.R.transpose() * c.T_wc.R).norm());
    CHECK_CLOSE(c.v_w, x.segment<3>(7).eval(), 1e-12);
    CHECK_CLOSE(c.omega_c, x.segment<3>(10).eval(), 1e-12);
  }
  INFO("largest difference over 300 frames: position " << max_p << " m, rotation " << max_r << " rad");
  CHECK(max_p < 1e-12);
  CHECK(max_r < 1e-12);
  // The motion moved: the check above is not between two identities.
  CHECK((sim::applyProcessMotion(base->at(10.0), m.at(10.0)).T_wc.t - tc.start.position).norm() > 0.01);
  CHECK(slam::so3Log(m.at(10.0).E).norm() > 1e-3);
}

TEST_CASE("process-model motion: rates are the derivatives of the pose between frames", "[process_motion][jacobian]") {
  // Within a frame interval the perturbation moves at constant velocity, so the composed
  // state's v, omega (and a, alpha, the base's and the composition's) are exact derivatives
  // there. Central differences with h = 1e-5 inside an interval (t away from frame times by
  // >= 1e-3 s). Exaggerated noise so that the cross terms matter: |d| reaches ~ 100 m by
  // 20 s, so the third derivatives (orbit rate 0.5 rad/s times d, u) are <= ~ 20 and the
  // truncation h^2/6 x 20 ~ 3e-10; rounding ~ 1e-16 x 100 / 1e-5 = 1e-9.
  const double rate = 30.0, h = 1e-5;
  slam::Rng rng(9);
  const sim::ProcessModelMotion m(processConfig(3.0, 4.0), rate, 601, rng);
  const auto base = sim::makeBaseTrajectory(slambot_test::perturbedOrbitConfig());
  const auto f = [&](double t) { return sim::applyProcessMotion(base->at(t), m.at(t)); };
  for (double t : {0.01, 1.005, 7.3421, 19.99, 25.0}) {  // 25 s: past the last frame (20 s)
    slambot_test::checkDerivatives(f, t, h, 1e-8, 1e-7);
  }
  SECTION("continuous pose at frame times; velocity of the interval that ends there") {
    for (int k : {1, 2, 150, 600}) {
      const double tk = k / rate;
      const sim::ProcessMotionSample a = m.at(tk), b = m.at(std::nextafter(tk, 1e9)), c = m.at(tk - 1e-3);
      INFO("frame " << k);
      CHECK_CLOSE(a.d_c, b.d_c, 1e-12);
      CHECK_CLOSE(a.E, b.E, 1e-12);
      CHECK(a.u_c == c.u_c);
      CHECK(a.w == c.w);
      // The midpoint of the interval lies halfway between its ends.
      const sim::ProcessMotionSample mid = m.at((k - 0.5) / rate), prev = m.at((k - 1) / rate);
      CHECK_CLOSE(mid.d_c, (0.5 * (prev.d_c + a.d_c)).eval(), 1e-12);
    }
  }
}

TEST_CASE("process-model motion: deterministic from its stream, identity with zero noise", "[process_motion][unit]") {
  const sim::JitterConfig cfg = processConfig(0.2, 0.1);
  slam::Rng r1(7, 3, "jitter"), r2(7, 3, "jitter"), r3(7, 4, "jitter");
  const sim::ProcessModelMotion a(cfg, 30.0, 200, r1), b(cfg, 30.0, 200, r2), c(cfg, 30.0, 200, r3);
  for (double t : {0.0, 0.5, 3.3, 6.6, 9.0}) {
    const sim::ProcessMotionSample sa = a.at(t), sb = b.at(t);
    CHECK(sa.d_c == sb.d_c);  // bit for bit
    CHECK(sa.E == sb.E);
    CHECK(sa.u_c == sb.u_c);
    CHECK(sa.w == sb.w);
  }
  CHECK_FALSE(a.at(3.3).d_c == c.at(3.3).d_c);  // another run draws another motion
  // Exactly 6 (frames - 1) normal draws: the streams continue alike after construction.
  slam::Rng fresh(7, 3, "jitter");
  for (int i = 0; i < 6 * 199; ++i) fresh.normal();
  CHECK(fresh.normal() == r1.normal());
  // Zero densities: the same draws, and the base pose unchanged bit for bit.
  slam::Rng r4(7, 3, "jitter");
  const sim::ProcessModelMotion z(processConfig(0.0, 0.0), 30.0, 200, r4);
  const auto base = sim::makeBaseTrajectory(slambot_test::perturbedOrbitConfig());
  for (double t : {0.0, 2.71, 6.6}) {
    const sim::CameraState b0 = base->at(t), s = sim::applyProcessMotion(b0, z.at(t));
    CHECK(s.T_wc.t == b0.T_wc.t);
    CHECK(s.T_wc.R == b0.T_wc.R);
    CHECK(s.v_w == b0.v_w);
    CHECK(s.omega_c == b0.omega_c);
  }
}

TEST_CASE("room_static_pm: the simulated truth is the same for every run order", "[process_motion][scenario]") {
  // Simulations of runs 2 and 0 built in either order draw the same camera truth: each run's
  // motion comes from its own "jitter" stream only.
  const sim::LoadResult lr = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_static_pm.yaml", {"duration=2"});
  REQUIRE(lr.ok());
  const sim::Scenario& s = *lr.scenario;
  REQUIRE(s.camera.jitter.type == sim::JitterConfig::Type::ProcessModel);
  std::vector<slam::SE3> first;
  {
    sim::Simulation r0(s, 0), r2(s, 2);
    while (!r0.done()) first.push_back(r0.step().camera.T_wc);
  }
  sim::Simulation r2(s, 2), r0(s, 0);
  std::size_t i = 0;
  bool moved = false;
  while (!r0.done()) {
    const slam::SE3 T = r0.step().camera.T_wc;
    CHECK(T.t == first[i].t);
    CHECK(T.R == first[i].R);
    moved = moved || !(T.R == first[0].R);
    ++i;
  }
  CHECK(moved);
}

TEST_CASE("room_static_pm: the run's memory estimate counts the motion's per-frame state", "[process_motion][unit]") {
  const sim::LoadResult pm = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_static_pm.yaml");
  REQUIRE(pm.ok());
  sim::Scenario hand = *pm.scenario;
  hand.camera.jitter.type = sim::JitterConfig::Type::Sinusoids;
  const double extra = sim::estimateRun(*pm.scenario, false).memory_bytes - sim::estimateRun(hand, false).memory_bytes;
  CHECK(extra == Approx(152.0 * pm.scenario->frameCount()));
}

TEST_CASE("room_static_pm: a batch with 1 and with 2 worker threads gives the same bytes", "[process_motion][montecarlo][scenario]") {
  // 4 runs of 1 s (31 frames), seed 3: the aggregate and each run's truth and estimate.
  namespace fs = std::filesystem;
  const sim::LoadResult lr =
      sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/room_static_pm.yaml", {"duration=1", "seed=3"});
  REQUIRE(lr.ok());
  const std::string tag = std::to_string(::getpid());
  const fs::path a = fs::temp_directory_path() / ("slambot_pm_jobs1_" + tag), b = fs::temp_directory_path() / ("slambot_pm_jobs2_" + tag);
  fs::remove_all(a);
  fs::remove_all(b);
  for (const auto& [dir, jobs] : {std::make_pair(a, 1), std::make_pair(b, 2)}) {
    sim::BatchOptions o;
    o.out = dir.string();
    o.runs = 4;
    o.jobs = jobs;
    o.overrides = {"duration=1", "seed=3"};
    CHECK(sim::runBatch(*lr.scenario, o).ran == 4);
  }
  using slambot_test::slurp;
  CHECK(slurp(a / "anees.csv") == slurp(b / "anees.csv"));
  CHECK(slurp(a / "mc_summary.json") == slurp(b / "mc_summary.json"));
  for (int r = 0; r < 4; ++r)
    for (const char* f : {"truth_cam.tum", "est_cam.tum", "metrics.csv"}) {
      INFO("run " << r << " " << f);
      const std::string run = sim::runFolderName(r);
      CHECK(slurp(a / "runs" / run / f) == slurp(b / "runs" / run / f));
    }
  CHECK(slurp(a / "runs/run_0000/truth_cam.tum") != slurp(a / "runs/run_0001/truth_cam.tum"));
  fs::remove_all(a);
  fs::remove_all(b);
}
