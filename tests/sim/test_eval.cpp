// Trajectory evaluation (sim/eval): readers, evo-style association, Umeyama alignment, APE
// and RPE with their statistics, on synthetic cases with known answers, on the example
// trajectories in shared/external/trajectories, and through `slambot eval`.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include "tests/support/command.hpp"
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "sim/eval/evaluate.hpp"
#include "slam/geometry/so3.hpp"

namespace fs = std::filesystem;
using namespace sim::eval;

namespace {

// Points on a twisted helix: not coplanar, deterministic.
Eigen::Matrix3Xd helixPoints(int n) {
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) {
    const double a = 0.37 * i;
    p.col(i) = slam::Vec3(2.0 * std::cos(a), 1.5 * std::sin(a), 0.1 * i + 0.3 * std::sin(2.1 * a));
  }
  return p;
}

// A smooth camera trajectory with rotations, n poses, stamps at 30 Hz from t0.
Trajectory makeTrajectory(int n, double t0 = 100.0) {
  Trajectory traj;
  for (int i = 0; i < n; ++i) {
    const double a = 0.05 * i;
    slam::SE3 T;
    T.R = slam::so3Exp(slam::Vec3(0.2 * std::sin(a), 0.3 * a, 0.1 * std::cos(1.3 * a)));
    T.t = slam::Vec3(3.0 * std::cos(a), 2.0 * std::sin(a), 0.05 * i);
    traj.t.push_back(t0 + i / 30.0);
    traj.poses.push_back(T);
  }
  return traj;
}

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

using Run = slambot_test::CommandResult;
Run runCli(const std::string& args) { return slambot_test::runSlambot(args); }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_eval_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

const fs::path kShared = fs::path(SLAMBOT_SOURCE_DIR "/../shared/external/trajectories");

}  // namespace

TEST_CASE("statistics follow numpy: population std, median of an even count, sse", "[eval][unit]") {
  const ErrorStatistics s = computeStatistics({1.0, 2.0, 3.0, 4.0});
  CHECK(s.n == 4);
  CHECK(s.mean == Approx(2.5));
  CHECK(s.median == Approx(2.5));
  CHECK(s.sse == Approx(30.0));
  CHECK(s.rmse == Approx(std::sqrt(7.5)));
  CHECK(s.std == Approx(std::sqrt(1.25)));  // ddof = 0
  CHECK(s.min == 1.0);
  CHECK(s.max == 4.0);
  const ErrorStatistics odd = computeStatistics({3.0, 1.0, 2.0});
  CHECK(odd.median == 2.0);
  CHECK(odd.std == Approx(std::sqrt(2.0 / 3.0)));
  CHECK(computeStatistics({}).n == 0);
  // A large common offset costs no digits of the spread (two passes: the mean first, then the
  // squared deviations from it), as for errors of poses far from the world origin.
  const ErrorStatistics big = computeStatistics({1e9 + 4.0, 1e9 + 7.0, 1e9 + 13.0, 1e9 + 16.0});
  CHECK(big.mean == Approx(1e9 + 10.0).epsilon(1e-15));
  CHECK(big.std == Approx(std::sqrt(22.5)).epsilon(1e-12));
}

TEST_CASE("Umeyama recovers a known Sim(3) and SE(3) exactly", "[eval][unit]") {
  const Eigen::Matrix3Xd src = helixPoints(40);
  Similarity3 truth;
  truth.R = slam::so3Exp(slam::Vec3(0.4, -1.1, 2.3));
  truth.t = slam::Vec3(1.5, -7.0, 0.25);
  for (double scale : {1.0, 0.37, 4.2}) {
    truth.scale = scale;
    Eigen::Matrix3Xd dst(3, src.cols());
    for (Eigen::Index i = 0; i < src.cols(); ++i) dst.col(i) = truth(src.col(i));
    const auto S = umeyamaAlignment(src, dst, true);
    REQUIRE(S);
    INFO("scale " << scale << "\nR =\n" << S->R << "\ntruth =\n" << truth.R);
    CHECK((S->R - truth.R).norm() < 1e-12);
    CHECK((S->t - truth.t).norm() < 1e-11);
    CHECK(S->scale == Approx(scale).epsilon(1e-12));
    if (scale == 1.0) {
      const auto rigid = umeyamaAlignment(src, dst, false);
      REQUIRE(rigid);
      CHECK(rigid->scale == 1.0);
      CHECK((rigid->R - truth.R).norm() < 1e-12);
      CHECK((rigid->t - truth.t).norm() < 1e-11);
    }
  }
}

TEST_CASE("Umeyama returns a rotation for mirrored data and nothing for degenerate data", "[eval][unit]") {
  const Eigen::Matrix3Xd src = helixPoints(30);
  Eigen::Matrix3Xd mirrored = src;
  mirrored.row(2) *= -1.0;
  const auto S = umeyamaAlignment(src, mirrored, true);
  REQUIRE(S);
  CHECK(S->R.determinant() == Approx(1.0));
  Eigen::Matrix3Xd line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = slam::Vec3(i, 2.0 * i, -i);
  CHECK_FALSE(umeyamaAlignment(line, line, true));
  CHECK_FALSE(umeyamaAlignment(src.leftCols(1), src.leftCols(1), false));
}

TEST_CASE("APE: zero against itself, zero after alignment of a rigid or scaled copy, known without",
          "[eval][unit]") {
  const Trajectory ref = makeTrajectory(200);
  EvalOptions opt;
  auto self = evaluate(ref, ref, opt, nullptr);
  REQUIRE(self);
  CHECK(self->ape.max == 0.0);
  CHECK(self->rpe.max < 1e-12);
  CHECK(self->association.size() == 200);

  // Translated copy: without alignment every error is |d|.
  const slam::Vec3 d(0.3, -0.4, 1.2);  // |d| = 1.3
  Trajectory shifted = ref;
  for (auto& T : shifted.poses) T.t += d;
  std::string err;
  auto none = evaluate(ref, shifted, opt, &err);
  REQUIRE(none);
  CHECK(none->ape.rmse == Approx(1.3));
  CHECK(none->ape.min == Approx(1.3));
  CHECK(none->ape.std == Approx(0.0).margin(1e-12));
  CHECK(none->ape.sse == Approx(200 * 1.69));
  CHECK(none->rpe.max < 1e-12);  // relative motion untouched

  // Rigid copy (rotation and translation of the whole trajectory) and a scaled one.
  Similarity3 S;
  S.R = slam::so3Exp(slam::Vec3(0.3, 0.2, -1.0));
  S.t = slam::Vec3(5.0, -2.0, 1.0);
  Trajectory rigid = ref;
  applySimilarity(S, &rigid);
  opt.align = AlignmentType::kSE3;
  auto se3 = evaluate(ref, rigid, opt, &err);
  REQUIRE(se3);
  CHECK(se3->ape.max < 1e-9);
  CHECK(se3->rpe.max < 1e-9);

  S.scale = 0.25;
  Trajectory scaled = ref;
  applySimilarity(S, &scaled);
  opt.align = AlignmentType::kSim3;
  auto sim3 = evaluate(ref, scaled, opt, &err);
  REQUIRE(sim3);
  CHECK(sim3->ape.max < 1e-9);
  CHECK(sim3->rpe.max < 1e-9);  // the estimate is scaled before RPE
  CHECK(sim3->alignment.scale == Approx(4.0));
  opt.align = AlignmentType::kSE3;
  auto se3_of_scaled = evaluate(ref, scaled, opt, &err);
  REQUIRE(se3_of_scaled);
  CHECK(se3_of_scaled->ape.rmse > 0.1);
}

TEST_CASE("RPE with delta 1 frame of a constant drift per frame is the drift", "[eval][unit]") {
  // P_k = Q_k with position + k d: E_i,i+1 has translation R_(i+1)^T d, so |d| every pair.
  const Trajectory ref = makeTrajectory(150);
  const slam::Vec3 d(0.01, -0.02, 0.02);  // |d| = 0.03
  Trajectory est = ref;
  for (std::size_t k = 0; k < est.size(); ++k) est.poses[k].t += static_cast<double>(k) * d;
  const RpeResult r1 = rpeTranslation(ref, est);
  REQUIRE(r1.pairs.size() == 149);
  CHECK(r1.pairs.front() == std::make_pair(std::size_t{0}, std::size_t{1}));
  const ErrorStatistics s1 = computeStatistics(r1.errors);
  CHECK(s1.min == Approx(0.03));
  CHECK(s1.max == Approx(0.03));
  CHECK(s1.rmse == Approx(0.03));
  // Delta 3 frames: pairs (0,3), (3,6), ... and error 3 |d|.
  RpeOptions o3;
  o3.delta = 3;
  const RpeResult r3 = rpeTranslation(ref, est, o3);
  CHECK(r3.pairs.size() == 49);
  CHECK(r3.pairs[1] == std::make_pair(std::size_t{3}, std::size_t{6}));
  CHECK(computeStatistics(r3.errors).mean == Approx(0.09));
}

TEST_CASE("rotation angle: exact at 0, tiny, 90 and 180 degrees", "[eval][unit]") {
  CHECK(rotationAngleDeg(slam::Mat3::Identity()) == 0.0);
  // 1e-9 rad: the trace rounds to 3, so acos((tr R - 1) / 2) would give 0; atan2 keeps the digits.
  CHECK(rotationAngleDeg(slam::rotX(1e-9)) == Approx(1e-9 * 180.0 / M_PI).epsilon(1e-9));
  CHECK(rotationAngleDeg(slam::rotY(M_PI / 2)) == Approx(90.0).epsilon(1e-14));
  CHECK(rotationAngleDeg(slam::rotZ(M_PI)) == Approx(180.0).epsilon(1e-14));
  CHECK(rotationAngleDeg(slam::rotZ(-M_PI + 1e-7)) == Approx(180.0 - 1e-7 * 180.0 / M_PI).epsilon(1e-12));
  CHECK(rotationAngleDeg(slam::so3Exp(slam::Vec3(0.3, -0.4, 1.2))) == Approx(1.3 * 180.0 / M_PI).epsilon(1e-13));
}

TEST_CASE("rotation APE of a constant rotation offset is its angle, and a yaw drift gives RPE per step",
          "[eval][unit]") {
  const Trajectory ref = makeTrajectory(120);
  EvalOptions opt;
  std::string msg;
  // Orientations turned by C = Exp(2 deg about a tilted axis) in the world, positions kept:
  // R_ref^T C R_ref has the angle of C at every pose; relative rotations are unchanged.
  const double a = 2.0 * M_PI / 180.0;
  const slam::Mat3 C = slam::so3Exp(a * slam::Vec3(1, 2, 2).normalized());
  Trajectory turned = ref;
  for (auto& T : turned.poses) T.R = C * T.R;
  const auto rep = evaluate(ref, turned, opt, &msg);
  REQUIRE(rep);
  CHECK(rep->ape_rotation.n == 120);
  CHECK(rep->ape_rotation.min == Approx(2.0).epsilon(1e-12));
  CHECK(rep->ape_rotation.max == Approx(2.0).epsilon(1e-12));
  CHECK(rep->ape_rotation.rmse == Approx(2.0).epsilon(1e-12));
  CHECK(rep->ape.max < 1e-12);           // positions untouched
  CHECK(rep->rpe_rotation.max < 1e-9);   // relative rotations untouched
  CHECK(rep->rpe_rotation.n == rep->rpe.n);

  // The whole trajectory moved rigidly by (C, t): SE(3) alignment takes it back, angle 0;
  // without alignment every pose is 2 degrees off.
  Trajectory moved = ref;
  for (auto& T : moved.poses) T.R = C * T.R, T.t = C * T.t + slam::Vec3(0.5, -1, 2);
  CHECK(evaluate(ref, moved, opt, &msg)->ape_rotation.median == Approx(2.0).epsilon(1e-12));
  opt.align = AlignmentType::kSE3;
  const auto aligned = evaluate(ref, moved, opt, &msg);
  REQUIRE(aligned);
  CHECK(aligned->ape_rotation.max < 1e-9);

  // A yaw drift of w per frame in the world, R_est_k = Rz(k w) R_ref_k: rot(E_k,k+1) =
  // R_(k+1)^T Rz(w) R_(k+1), angle w for every pair (3 w with delta 3); APE angle k w, so over
  // 0..n-1 the mean is w (n - 1) / 2, the max (n - 1) w, the median w (n - 1) / 2.
  opt.align = AlignmentType::kNone;
  const double w_deg = 0.25;
  Trajectory drift = ref;
  for (std::size_t k = 0; k < drift.size(); ++k)
    drift.poses[k].R = slam::rotZ(static_cast<double>(k) * w_deg * M_PI / 180.0) * drift.poses[k].R;
  const auto d1 = evaluate(ref, drift, opt, &msg);
  REQUIRE(d1);
  CHECK(d1->rpe_rotation.n == 119);
  CHECK(d1->rpe_rotation.min == Approx(w_deg).epsilon(1e-9));
  CHECK(d1->rpe_rotation.max == Approx(w_deg).epsilon(1e-9));
  CHECK(d1->rpe_rotation.rmse == Approx(w_deg).epsilon(1e-9));
  CHECK(d1->ape_rotation.max == Approx(119 * w_deg).epsilon(1e-9));
  CHECK(d1->ape_rotation.mean == Approx(119 * w_deg / 2).epsilon(1e-9));
  CHECK(d1->ape_rotation.median == Approx(119 * w_deg / 2).epsilon(1e-9));
  // RMSE of k w over k = 0..n-1: w sqrt((n - 1)(2n - 1) / 6).
  CHECK(d1->ape_rotation.rmse == Approx(w_deg * std::sqrt(119.0 * 239.0 / 6.0)).epsilon(1e-9));
  opt.rpe.delta = 3;
  const auto d3 = evaluate(ref, drift, opt, &msg);
  REQUIRE(d3);
  CHECK(d3->rpe_rotation.n == 39);
  CHECK(d3->rpe_rotation.mean == Approx(3 * w_deg).epsilon(1e-9));
}

TEST_CASE("RPE pairs by path length follow evo's consecutive rule", "[eval][unit]") {
  // Positions 0, 0.5, ..., 4 m on a line: the path first reaches 1 m at index 2, then every
  // 2 poses; evo keeps 2, 4, 6, 8 (not 0) and pairs them consecutively.
  std::vector<slam::SE3> poses(9);
  for (int i = 0; i < 9; ++i) poses[i].t = slam::Vec3(0.5 * i, 0.0, 0.0);
  const IndexPairs p = pairsByPath(poses, 1.0);
  REQUIRE(p.size() == 3);
  CHECK(p[0] == std::make_pair(std::size_t{2}, std::size_t{4}));
  CHECK(p[2] == std::make_pair(std::size_t{6}, std::size_t{8}));
  CHECK(pairsByPath(poses, 10.0).empty());
  CHECK(pairsByFrames(5, 2) == IndexPairs{{0, 2}, {2, 4}});
  CHECK(pairsByFrames(5, 5).empty());
}

TEST_CASE("association searches from the shorter trajectory, nearest stamp within max_diff", "[eval][unit]") {
  const std::vector<double> ref = {0.0, 0.1, 0.2, 0.3, 0.4, 0.5};
  // Shorter estimate: 0.104 -> 0.1; 0.25 is 0.05 from both 0.2 and 0.3 (first wins, as
  // numpy.argmin); 0.33 too far at max_diff 0.01 unless the tolerance is raised.
  const std::vector<double> est = {0.104, 0.2995, 0.33};
  Association a = associate(ref, est, {0.01, 0.0});
  REQUIRE(a.size() == 2);
  CHECK(a.ref_index == std::vector<std::size_t>{1, 3});
  CHECK(a.est_index == std::vector<std::size_t>{0, 1});
  a = associate(ref, est, {0.05, 0.0});
  REQUIRE(a.size() == 3);
  CHECK(a.ref_index[2] == 3);  // 0.33 and 0.2995 both match 0.3: no uniqueness, as in evo
  a = associate(ref, {0.25}, {0.06, 0.0});
  REQUIRE(a.size() == 1);
  CHECK(a.ref_index[0] == 2);
  // Offset added to the estimate's stamps.
  a = associate(ref, {1.104, 1.2995}, {0.01, -1.0});
  CHECK(a.ref_index == std::vector<std::size_t>{1, 3});
  // Longer estimate: search runs from the reference; offset applied with the opposite sign
  // to the reference, which is the same rule.
  a = associate({0.104, 0.2995}, {0.0, 0.1, 0.2, 0.3, 0.4}, {0.01, 0.0});
  CHECK(a.ref_index == std::vector<std::size_t>{0, 1});
  CHECK(a.est_index == std::vector<std::size_t>{1, 3});
  a = associate({1.104, 1.2995}, {0.0, 0.1, 0.2, 0.3, 0.4}, {0.01, 1.0});
  CHECK(a.est_index == std::vector<std::size_t>{1, 3});
  // Unsorted stamps take the linear scan and give the same answer.
  a = associate({0.3, 0.0, 0.5, 0.1, 0.2, 0.4}, {0.104}, {0.01, 0.0});
  CHECK(a.ref_index == std::vector<std::size_t>{3});
}

TEST_CASE("readers: TUM with comments, KITTI rows, and errors that name file:line and what was expected", "[eval][unit]") {
  const fs::path dir = scratch("readers");
  {
    std::ofstream(dir / "ok.tum") << "# t tx ty tz qx qy qz qw\n\n1.0 1 2 3 0 0 0 1\n2.0\t4 5 6 0 0 0.7071068 0.7071068\r\n";
    std::ofstream(dir / "cols.tum") << "# header\n1.0 1 2 3 0 0 0 1\n2.0 1 2 3 0 0 1\n";
    std::ofstream(dir / "nan.tum") << "1.0 1 2 x 0 0 0 1\n";
    std::ofstream(dir / "zeroq.tum") << "1.0 1 2 3 0 0 0 0\n";
    std::ofstream(dir / "ok.kitti") << "1 0 0 5 0 1 0 6 0 0 1 7\n";
    std::ofstream(dir / "cols.kitti") << "1 0 0 5 0 1 0 6 0 0 1 7\n1 0 0 5 0 1 0 6 0 0 1\n";
  }
  Trajectory t;
  ReadError err;
  REQUIRE(readTum((dir / "ok.tum").string(), &t, &err));
  REQUIRE(t.size() == 2);
  CHECK(t.t[1] == 2.0);
  CHECK((t.poses[1].t - slam::Vec3(4, 5, 6)).norm() == 0.0);
  CHECK((t.poses[1].R - slam::rotZ(M_PI / 2)).norm() < 1e-6);

  CHECK_FALSE(readTum((dir / "cols.tum").string(), &t, &err));
  CHECK(err.str().find("cols.tum:3: expected 8 columns") != std::string::npos);
  CHECK_FALSE(readTum((dir / "nan.tum").string(), &t, &err));
  CHECK(err.str().find("nan.tum:1: column 4: expected a finite number, found 'x'") != std::string::npos);
  CHECK_FALSE(readTum((dir / "zeroq.tum").string(), &t, &err));
  CHECK(err.line == 1);
  CHECK_FALSE(readTum((dir / "missing.tum").string(), &t, &err));
  CHECK(err.str().find("missing.tum: cannot open") != std::string::npos);

  REQUIRE(readKitti((dir / "ok.kitti").string(), &t, &err));
  CHECK_FALSE(t.hasTimestamps());
  CHECK((t.poses[0].t - slam::Vec3(5, 6, 7)).norm() == 0.0);
  CHECK_FALSE(readKitti((dir / "cols.kitti").string(), &t, &err));
  CHECK(err.str().find("cols.kitti:2: expected 12 columns") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("kitti_t: the time then 3x4 rows, times must increase, and kittiLine reads back exactly", "[eval][unit]") {
  const fs::path dir = scratch("kitti_t");
  {
    std::ofstream(dir / "ok.txt") << "0 1 0 0 5 0 1 0 6 0 0 1 7\n0.1038752 1 0 0 8 0 1 0 6 0 0 1 7\n";
    std::ofstream(dir / "back.txt") << "0.5 1 0 0 5 0 1 0 6 0 0 1 7\n0.5 1 0 0 8 0 1 0 6 0 0 1 7\n";
    std::ofstream(dir / "twelve.txt") << "1 0 0 5 0 1 0 6 0 0 1 7\n";
  }
  Trajectory t;
  ReadError err;
  REQUIRE(readKittiTimed((dir / "ok.txt").string(), &t, &err));
  REQUIRE(t.hasTimestamps());
  CHECK(t.t[1] == 0.1038752);
  CHECK((t.poses[1].t - slam::Vec3(8, 6, 7)).norm() == 0.0);
  CHECK_FALSE(readKittiTimed((dir / "back.txt").string(), &t, &err));
  CHECK(err.str().find("back.txt:2: times must increase") != std::string::npos);
  CHECK_FALSE(readKittiTimed((dir / "twelve.txt").string(), &t, &err));
  CHECK(err.str().find("expected 13 columns (t r11") != std::string::npos);

  slam::SE3 T;
  T.R = slam::rotZ(0.3) * slam::rotX(-1.2);
  T.t = slam::Vec3(1.0 / 3.0, -2e-7, 123.456789);
  std::ofstream(dir / "one.kitti") << kittiLine(T);
  REQUIRE(readKitti((dir / "one.kitti").string(), &t, &err));
  CHECK(t.poses[0].t == T.t);
  CHECK(t.poses[0].R == T.R);
  fs::remove_all(dir);
}

TEST_CASE("final drift: the last pose's APE over the reference path length", "[eval][unit]") {
  // Reference: 10 steps of 1 m along x; estimate: the same with a y error growing 0.1 m a step.
  Trajectory ref, est;
  for (int i = 0; i <= 10; ++i) {
    slam::SE3 a, b;
    a.t = slam::Vec3(i, 0, 0);
    b.t = slam::Vec3(i, 0.1 * i, 0);
    ref.poses.push_back(a);
    est.poses.push_back(b);
  }
  EvalOptions opt;
  std::string error;
  const auto rep = evaluate(ref, est, opt, &error);
  REQUIRE(rep);
  CHECK(rep->path_length == Approx(10.0));
  CHECK(rep->final_error == Approx(1.0));
  CHECK(rep->final_drift_percent == Approx(10.0));
  const nlohmann::json j = toJson(*rep);
  CHECK(j["final"]["drift_percent"].get<double>() == Approx(10.0));
}

// Reference figures below come from an independent numpy transcription of evo's algorithms
// (sync.associate_trajectories, geometry.umeyama_alignment, PosePath3D.align, metrics.APE/RPE,
// filters.filter_pairs_by_index/path) run on the same files, since evo's documentation shows
// these examples as plots, not numbers (no published figures for these files were found).
TEST_CASE("KITTI 00 ORB-SLAM vs ground truth: invariants and evo-equivalent figures", "[eval][scenario]") {
  if (!fs::exists(kShared / "KITTI_00_gt.txt")) {
    WARN("shared/external/trajectories not found beside the checkout; test not run");
    return;
  }
  Trajectory ref, est;
  ReadError err;
  REQUIRE(readKitti((kShared / "KITTI_00_gt.txt").string(), &ref, &err));
  REQUIRE(readKitti((kShared / "KITTI_00_ORB.txt").string(), &est, &err));
  REQUIRE(ref.size() == 4541);
  REQUIRE(est.size() == 4541);
  EvalOptions opt;
  std::string msg;
  const auto none = evaluate(ref, est, opt, &msg);
  opt.align = AlignmentType::kSE3;
  const auto se3 = evaluate(ref, est, opt, &msg);
  opt.align = AlignmentType::kSim3;
  const auto sim3 = evaluate(ref, est, opt, &msg);
  REQUIRE(none);
  REQUIRE(se3);
  REQUIRE(sim3);
  CHECK(sim3->ape.rmse <= se3->ape.rmse);
  CHECK(se3->ape.rmse <= none->ape.rmse);
  CHECK(std::isfinite(sim3->ape.sse));
  CHECK(se3->ape.n == 4541);
  CHECK(se3->rpe.n == 4540);
  CHECK(se3->rpe.rmse == Approx(none->rpe.rmse).epsilon(1e-9));  // SE(3) alignment leaves RPE
  const double tol = 1e-6;
  CHECK(none->ape.rmse == Approx(7.790288882656827).epsilon(tol));
  CHECK(se3->ape.rmse == Approx(1.3034497145650565).epsilon(tol));
  CHECK(se3->ape.mean == Approx(1.1569971285390057).epsilon(tol));
  CHECK(se3->ape.median == Approx(1.065624769555858).epsilon(tol));
  CHECK(se3->ape.std == Approx(0.6002822693968419).epsilon(tol));
  CHECK(se3->ape.max == Approx(3.587949120678979).epsilon(tol));
  CHECK(sim3->ape.rmse == Approx(0.9377090736114022).epsilon(tol));
  CHECK(sim3->alignment.scale == Approx(1.0046980764526623).epsilon(tol));
  CHECK(se3->rpe.rmse == Approx(0.028120377017393464).epsilon(tol));
  CHECK(sim3->rpe.rmse == Approx(0.02782245334356229).epsilon(tol));
  opt.rpe.delta = 100.0;
  opt.rpe.unit = DeltaUnit::kMeters;
  const auto m100 = evaluate(ref, est, opt, &msg);
  REQUIRE(m100);
  CHECK(m100->rpe.n == 36);
  CHECK(m100->rpe.rmse == Approx(1.1071813998773081).epsilon(tol));
  // Rotation angles [deg], against an independent numpy computation (acos of the trace of each
  // KITTI matrix after projection onto SO(3) by SVD, as evo's scipy conversion does; on the
  // raw rows acos is off by 2.5% for the 0.05-degree steps of the RPE).
  CHECK(none->ape_rotation.rmse == Approx(1.6095587106294282).epsilon(tol));
  CHECK(se3->ape_rotation.rmse == Approx(0.7563005166369291).epsilon(tol));
  CHECK(se3->ape_rotation.median == Approx(0.5278913641246572).epsilon(tol));
  CHECK(sim3->ape_rotation.rmse == Approx(se3->ape_rotation.rmse).epsilon(1e-12));  // scale turns nothing
  CHECK(none->rpe_rotation.rmse == Approx(0.11497352125139915).epsilon(tol));
  CHECK(se3->rpe_rotation.max == Approx(2.1966154069418633).epsilon(tol));
}

TEST_CASE("TUM fr2/desk ORB-SLAM mono keyframes vs ground truth: association, sim3, figures", "[eval][scenario]") {
  if (!fs::exists(kShared / "fr2_desk_groundtruth.txt")) {
    WARN("shared/external/trajectories not found beside the checkout; test not run");
    return;
  }
  Trajectory ref, est;
  ReadError err;
  REQUIRE(readTum((kShared / "fr2_desk_groundtruth.txt").string(), &ref, &err));
  REQUIRE(readTum((kShared / "fr2_desk_ORB_kf_mono.txt").string(), &est, &err));
  REQUIRE(est.size() == 157);
  // Independent count: estimate stamps with some reference stamp within 0.01 s (brute force).
  std::size_t expected = 0;
  for (double te : est.t) {
    double best = 1e300;
    for (double tr : ref.t) best = std::min(best, std::abs(tr - te));
    if (best <= 0.01) ++expected;
  }
  EvalOptions opt;
  std::string msg;
  const auto none = evaluate(ref, est, opt, &msg);
  opt.align = AlignmentType::kSE3;
  const auto se3 = evaluate(ref, est, opt, &msg);
  opt.align = AlignmentType::kSim3;
  const auto sim3 = evaluate(ref, est, opt, &msg);
  REQUIRE(none);
  REQUIRE(se3);
  REQUIRE(sim3);
  CHECK(sim3->association.size() == expected);
  CHECK(expected == 118);
  CHECK(sim3->ape.rmse <= se3->ape.rmse);
  CHECK(se3->ape.rmse <= none->ape.rmse);
  CHECK(sim3->ape.rmse < 0.05);  // monocular keyframes, a few cm at most after Sim(3)
  CHECK(sim3->alignment.scale > 0.1);
  const double tol = 1e-6;
  CHECK(sim3->ape.rmse == Approx(0.0077292647834240995).epsilon(tol));
  CHECK(sim3->ape.median == Approx(0.00709982221133377).epsilon(tol));
  CHECK(sim3->ape.std == Approx(0.0030463378840978397).epsilon(tol));
  CHECK(sim3->alignment.scale == Approx(2.22802175).epsilon(1e-6));
  CHECK(se3->ape.rmse == Approx(0.9390492628342705).epsilon(tol));
  CHECK(sim3->rpe.rmse == Approx(0.007069324681400363).epsilon(tol));
  opt.rpe.delta = 0.5;
  opt.rpe.unit = DeltaUnit::kMeters;
  const auto m05 = evaluate(ref, est, opt, &msg);
  REQUIRE(m05);
  CHECK(m05->rpe.n == 22);
  CHECK(m05->rpe.rmse == Approx(0.012093966798255473).epsilon(tol));
  // Rotation angles [deg] against an independent numpy computation (acos of the trace).
  CHECK(none->ape_rotation.rmse == Approx(119.04975432875243).epsilon(tol));
  CHECK(se3->ape_rotation.rmse == Approx(0.8990557469367777).epsilon(tol));
  CHECK(se3->ape_rotation.max == Approx(1.3727157571732471).epsilon(tol));
  CHECK(sim3->ape_rotation.median == Approx(0.8560428315988204).epsilon(tol));
  CHECK(none->rpe_rotation.rmse == Approx(0.38709138324781583).epsilon(tol));
  CHECK(sim3->rpe_rotation.n == 117);
}

TEST_CASE("slambot eval: bad files give file:line, exit 2 and no JSON, and a good run writes JSON", "[eval][cli]") {
  const fs::path dir = scratch("cli");
  const Trajectory traj = makeTrajectory(50);
  {
    std::ofstream ok(dir / "ref.tum");
    ok.precision(17);
    for (std::size_t i = 0; i < traj.size(); ++i) {
      const auto& T = traj.poses[i];
      const Eigen::Quaterniond q(T.R);
      ok << traj.t[i] << " " << T.t.x() << " " << T.t.y() << " " << T.t.z() << " " << q.x() << " " << q.y() << " "
         << q.z() << " " << q.w() << "\n";
    }
  }
  {
    std::ofstream bad(dir / "bad.tum");
    bad << "# estimate\n100.0 1 2 3 0 0 0 1\n100.1 1 2 three 0 0 0 1\n";
    std::ofstream cols(dir / "cols.kitti");
    cols << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n";
  }
  const std::string json = (dir / "out.json").string();
  const std::string ref = (dir / "ref.tum").string();

  Run r = runCli("eval --ref " + ref + " --est " + (dir / "bad.tum").string() + " --json " + json);
  INFO(r.out);
  CHECK(r.code == 2);
  CHECK(r.out.find((dir / "bad.tum").string() + ":3: column 4: expected a finite number") != std::string::npos);
  CHECK_FALSE(fs::exists(json));
  CHECK_FALSE(fs::exists(json + ".tmp"));

  r = runCli("eval --ref " + (dir / "missing.tum").string() + " --est " + ref + " --json " + json);
  CHECK(r.code == 2);
  CHECK(r.out.find("missing.tum: cannot open") != std::string::npos);
  CHECK_FALSE(fs::exists(json));

  r = runCli("eval --format kitti --ref " + (dir / "cols.kitti").string() + " --est " + (dir / "cols.kitti").string() +
             " --json " + json);
  CHECK(r.code == 2);
  CHECK(r.out.find("cols.kitti:2: expected 12 columns") != std::string::npos);
  CHECK_FALSE(fs::exists(json));

  r = runCli("eval --ref " + ref + " --est " + ref + " --delta 0 --json " + json);
  CHECK(r.code == 2);
  CHECK_FALSE(fs::exists(json));

  r = runCli("eval --ref " + ref + " --est " + ref + " --t-offset 50 --json " + json);
  CHECK(r.code == 2);
  CHECK(r.out.find("no matching timestamps") != std::string::npos);
  CHECK_FALSE(fs::exists(json));

  r = runCli("eval --ref " + ref + " --est " + ref + " --align sim3 --json " + json);
  CHECK(r.code == 0);
  REQUIRE(fs::exists(json));
  CHECK_FALSE(fs::exists(json + ".tmp"));
  const auto j = nlohmann::json::parse(readAll(json));
  CHECK(j["ape"]["n"] == 50);
  CHECK(j["ape"]["rmse"].get<double>() < 1e-6);
  CHECK(j["rpe"]["n"] == 49);
  CHECK(j["alignment"]["type"] == "sim3");
  CHECK(j["alignment"]["scale"].get<double>() == Approx(1.0));
  CHECK(j["pairs"]["associated"] == 50);
  for (const char* k : {"rmse", "mean", "median", "std", "min", "max", "sse", "n"}) CHECK(j["rpe"].contains(k));
  CHECK(j["ape_rotation"]["pose_relation"] == "angle_deg");
  CHECK(j["rpe_rotation"]["n"] == 49);

  // An estimate with every orientation yawed by 3 degrees in the world: rotation APE 3 deg in
  // the text table and in the JSON, rotation RPE 0 (the relative rotations are unchanged).
  {
    std::ofstream yawed(dir / "yawed.tum");
    yawed.precision(17);
    const slam::Mat3 C = slam::rotZ(3.0 * M_PI / 180.0);
    for (std::size_t i = 0; i < traj.size(); ++i) {
      const auto& T = traj.poses[i];
      const Eigen::Quaterniond q(C * T.R);
      yawed << traj.t[i] << " " << T.t.x() << " " << T.t.y() << " " << T.t.z() << " " << q.x() << " " << q.y()
            << " " << q.z() << " " << q.w() << "\n";
    }
  }
  r = runCli("eval --ref " + ref + " --est " + (dir / "yawed.tum").string() + " --json " + json);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("APE [m]      APE [deg]        RPE [m]      RPE [deg]") != std::string::npos);
  // (The translation RPE is not 0: the estimate's relative translations are expressed in its
  // turned camera frames.)
  const std::size_t rmse_at = r.out.find("\nrmse           0.000000       3.000000 ");
  REQUIRE(rmse_at != std::string::npos);
  CHECK(r.out.substr(rmse_at + 1, r.out.find('\n', rmse_at + 1) - rmse_at - 1).substr(53) == "       0.000000");
  const auto jy = nlohmann::json::parse(readAll(json));
  CHECK(jy["ape_rotation"]["rmse"].get<double>() == Approx(3.0).epsilon(1e-9));
  CHECK(jy["ape_rotation"]["max"].get<double>() == Approx(3.0).epsilon(1e-9));
  CHECK(jy["rpe_rotation"]["max"].get<double>() < 1e-6);
  CHECK(jy["rpe_rotation"]["delta_unit"] == "f");
  fs::remove_all(dir);
}
