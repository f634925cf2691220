// Consistency of the visual-inertial EKF on simulated data (tests/slam/vislam_sim.hpp): the pose
// ANEES over seeded runs inside the two-sided 95% chi-square band, Localize and Slam, and dead
// reckoning's error growing beside SLAM's bounded one.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <Eigen/Eigenvalues>

#include "slam/util/chi_square.hpp"
#include "tests/slam/vislam_sim.hpp"

using namespace slam;

namespace {

struct Anees {
  std::vector<double> per_frame;
  double fraction_in_band = 0, fraction_above = 0, mean = 0, lo = 0, hi = 0;
  std::vector<double> rms_position;  // over runs, per frame
};

Anees anees(const slam_test::VislamSim& s, VislamMode mode, int runs, std::uint64_t first_seed,
            VislamErrorForm form = VislamErrorForm::Body, VislamLandmarks landmarks = VislamLandmarks::Xyz) {
  VislamOptions o;
  o.mode = mode;
  o.error_form = form;
  o.landmarks = landmarks;
  o.drop_after_frames = 1000;  // the loop's landmarks stay, so returning closes it
  Anees a;
  a.per_frame.assign(static_cast<std::size_t>(s.frames), 0.0);
  a.rms_position.assign(static_cast<std::size_t>(s.frames), 0.0);
  for (int r = 0; r < runs; ++r) {
    const auto run = slam_test::simulateVislam(s, first_seed + static_cast<std::uint64_t>(r));
    const auto score = slam_test::runVislam(s, run, o);
    REQUIRE_FALSE(score.diverged);
    for (int k = 0; k < s.frames; ++k) {
      a.per_frame[k] += score.nees[k] / runs;
      a.rms_position[k] += score.position_error[k] * score.position_error[k] / runs;
    }
  }
  for (double& e : a.rms_position) e = std::sqrt(e);
  a.lo = chiSquareQuantile(0.025, 6 * runs) / runs;
  a.hi = chiSquareQuantile(0.975, 6 * runs) / runs;
  int in = 0;
  for (double v : a.per_frame) {
    in += v >= a.lo && v <= a.hi;
    a.fraction_above += v > a.hi ? 1.0 / s.frames : 0.0;
    a.mean += v / s.frames;
  }
  a.fraction_in_band = static_cast<double>(in) / s.frames;
  return a;
}

}  // namespace

// Test size: 4 runs of 300 frames (30 s, 1.5 loops, 120 landmarks) per mode at each of the base
// seeds 1000 and 2000 (runs seed, seed + 1, ...). The per-frame ANEES over 4 runs falls in its
// two-sided 95% band for 95% of the frames of a consistent filter; the frames are correlated,
// so the fraction scatters: at least 80% is asserted (measured: docs/vislam.md). The mean over
// the frames of the ANEES is inside that band too (it varies less than one frame's ANEES).
TEST_CASE("vislam consistency: pose ANEES of Localize and Slam in the 95% band, dead reckoning drifts", "[vislam][statistical]") {
  slam_test::VislamSim s;
  const int runs = 4;
  for (std::uint64_t seed : {1000u, 2000u}) {
    const Anees loc = anees(s, VislamMode::Localize, runs, seed);
    const Anees slam = anees(s, VislamMode::Slam, runs, seed);
    const Anees dr = anees(s, VislamMode::DeadReckoning, runs, seed);
    std::printf("seed %llu, %d runs: band [%.3f, %.3f]; localize in band %.3f ANEES %.3f; slam %.3f ANEES %.3f; dr %.3f ANEES %.3f; "
                "rms position error at frames 30/150/300: dr %.3f %.3f %.3f slam %.3f %.3f %.3f\n",
                static_cast<unsigned long long>(seed), runs, loc.lo, loc.hi, loc.fraction_in_band, loc.mean,
                slam.fraction_in_band, slam.mean, dr.fraction_in_band, dr.mean, dr.rms_position[29], dr.rms_position[149],
                dr.rms_position[299], slam.rms_position[74], slam.rms_position[149], slam.rms_position[299]);
    for (const Anees* a : {&loc, &slam}) {
      CHECK(a->fraction_in_band >= 0.8);
      CHECK(a->mean >= a->lo);
      CHECK(a->mean <= a->hi);
    }
    // Dead reckoning's error grows; SLAM's, which closes the loop on its landmarks, does not.
    CHECK(dr.rms_position[299] > 1.5 * dr.rms_position[29]);
    CHECK(dr.rms_position[299] > 3.0 * slam.rms_position[299]);
    const double slam_first_half = *std::max_element(slam.rms_position.begin(), slam.rms_position.begin() + 150);
    CHECK(slam.rms_position[299] <= slam_first_half);
  }
}

// Localisation on the known map, both error forms, seeds 1, 100001 and 200001 (50 runs each):
// >= 90% of frames in the two-sided 95% band at each seed (measured 0.940-0.967). SLAM is tested by the 150-run tests below: its per-seed fraction is
// not (docs/vislam.md, "The second simulator"); the body form's SLAM is overconfident at seed
// 100001 (0.240 in band, ANEES 7.48: the spurious information of that form, docs/vislam.md
// "Error forms") and is not asserted.
TEST_CASE("vislam consistency over 50 runs: localisation has >= 90% of frames in the two-sided 95% ANEES band", "[vislam][statistical][slow]") {
  slam_test::VislamSim s;
  const int runs = 50;
  for (VislamErrorForm form : {VislamErrorForm::Invariant, VislamErrorForm::Body}) {
    for (std::uint64_t seed : {1u, 100001u, 200001u}) {
      const Anees a = anees(s, VislamMode::Localize, runs, seed, form);
      std::printf("%s form, localize, %d runs from seed %llu: %.3f of %d frames in [%.3f, %.3f] (%.3f above), ANEES %.3f\n",
                  vislamErrorFormName(form), runs, static_cast<unsigned long long>(seed), a.fraction_in_band, s.frames, a.lo,
                  a.hi, a.fraction_above, a.mean);
      CHECK(a.fraction_in_band >= 0.9);
    }
  }
}

// The anchored inverse-depth landmarks (invariant form) on the same runs as the test above:
// 4 runs at base seeds 1000 and 2000; the mean over the frames of the 4-run ANEES inside the
// 4-run band (measured 6.81 and 7.27 in [3.10, 9.84]; frames in band 0.76 and 0.94, so the 0.8
// of the test above is not asserted here: docs/vislam.md).
TEST_CASE("vislam consistency: SLAM with anchored inverse-depth landmarks, mean ANEES in the 95% band", "[vislam][statistical]") {
  slam_test::VislamSim s;
  for (std::uint64_t seed : {1000u, 2000u}) {
    const Anees a = anees(s, VislamMode::Slam, 4, seed, VislamErrorForm::Invariant, VislamLandmarks::AnchoredInverseDepth);
    std::printf("anchored, seed %llu, 4 runs: %.3f in band [%.3f, %.3f], ANEES %.3f\n", static_cast<unsigned long long>(seed),
                a.fraction_in_band, a.lo, a.hi, a.mean);
    CHECK(a.mean >= a.lo);
    CHECK(a.mean <= a.hi);
  }
}

// Anchored inverse-depth SLAM (invariant form), 50 runs at each of the seeds 1, 100001 and
// 200001 (150 runs). The frames-in-band fraction of one 50-run batch is a weak statistic here:
// the loop's landmarks stay in the state, so a run's NEES is strongly autocorrelated (lag 10:
// 0.69, lag 100: 0.29) and whole stretches of frames leave the band together. Measured: 0.887 /
// 0.883 / 0.907 in band, while a filter that is consistent by construction, with the same
// autocorrelation, reaches 0.9 in only 82% of 50-run batches (docs/vislam.md, "The second
// simulator"). So the test asserts statistics whose size is known:
// - the pooled ANEES of the 150 runs equals the dof: |ANEES - 6| < 1.96 se, se from the runs'
//   own time-averaged NEES (independent across runs), size 5%; measured 5.98, se 0.18;
// - the per-frame NEES exceeds the chi-square(6) 0.9 and 0.99 quantiles as often as it should,
//   within 2.58 se each (size 1% each); measured 0.097 and 0.0080;
// - the mean over the three seeds of the fraction of frames in band is not below the 1%
//   quantile of its null distribution, simulated (400 triples of 50-run batches, seed 7) from
//   chi-square(6) processes with the measured autocorrelation.
namespace {

// The per-frame NEES of `runs` runs from `seed` (runs x frames).
Eigen::MatrixXd neesMatrix(const slam_test::VislamSim& s, int runs, std::uint64_t seed, VislamLandmarks landmarks) {
  VislamOptions o;
  o.mode = VislamMode::Slam;
  o.error_form = VislamErrorForm::Invariant;
  o.landmarks = landmarks;
  o.drop_after_frames = 1000;
  Eigen::MatrixXd N(runs, s.frames);
  for (int r = 0; r < runs; ++r) {
    const auto score = slam_test::runVislam(s, slam_test::simulateVislam(s, seed + static_cast<std::uint64_t>(r)), o);
    REQUIRE_FALSE(score.diverged);
    for (int k = 0; k < s.frames; ++k) N(r, k) = score.nees[static_cast<std::size_t>(k)];
  }
  return N;
}

double fractionInBand(const Eigen::MatrixXd& N, double lo, double hi) {
  const Eigen::RowVectorXd a = N.colwise().mean();
  int in = 0;
  for (int k = 0; k < a.size(); ++k) in += a(k) >= lo && a(k) <= hi;
  return static_cast<double>(in) / static_cast<double>(a.size());
}

// The checks of a consistent filter's NEES described above, on SLAM (invariant form) with the
// given landmarks.
void checkConsistentNees(VislamLandmarks landmarks) {
  slam_test::VislamSim s;
  const int runs = 50, T = s.frames, dof = 6;
  const double lo = chiSquareQuantile(0.025, dof * runs) / runs, hi = chiSquareQuantile(0.975, dof * runs) / runs;
  std::vector<Eigen::MatrixXd> batches;
  double mean_fraction = 0.0;
  for (std::uint64_t seed : {1u, 100001u, 200001u}) {
    batches.push_back(neesMatrix(s, runs, seed, landmarks));
    const double f = fractionInBand(batches.back(), lo, hi);
    mean_fraction += f / 3.0;
    std::printf("%s landmarks, invariant slam, 50 runs from seed %llu: %.3f of %d frames in [%.3f, %.3f], ANEES %.3f\n",
                vislamLandmarksName(landmarks), static_cast<unsigned long long>(seed), f, T, lo, hi, batches.back().mean());
  }
  Eigen::MatrixXd N(3 * runs, T);
  N << batches[0], batches[1], batches[2];
  const int R = static_cast<int>(N.rows());

  // Pooled ANEES against the dof, with the standard error of the runs' time averages.
  const Eigen::VectorXd run_mean = N.rowwise().mean();
  const double anees = run_mean.mean();
  const double se = std::sqrt((run_mean.array() - anees).square().sum() / (R - 1) / R);
  std::printf("pooled over %d runs: ANEES %.3f, se %.3f\n", R, anees, se);
  CHECK(std::abs(anees - dof) < 1.96 * se);

  // Exceedances of the chi-square quantiles, each with the se of the runs' own exceedance rates.
  for (double q : {0.9, 0.99}) {
    const double th = chiSquareQuantile(q, dof);
    const Eigen::VectorXd rate = (N.array() > th).cast<double>().rowwise().mean();
    const double m = rate.mean(), se_q = std::sqrt((rate.array() - m).square().sum() / (R - 1) / R);
    std::printf("NEES above the chi-square(6) %.2f quantile: %.4f of frames (expected %.3f, se %.4f)\n", q, m, 1 - q, se_q);
    CHECK(std::abs(m - (1 - q)) < 2.58 * se_q);
  }

  // The null distribution of the frames-in-band fraction: NEES = |e_k|^2 with e a 6-vector whose
  // components are Gaussian processes of autocorrelation rho_e(l) = sqrt(rho_NEES(l)) (for a
  // chi-square of Gaussians, corr(|e_k|^2, |e_k+l|^2) = rho_e(l)^2), rho_NEES measured on N.
  const Eigen::MatrixXd D = N.rowwise() - N.colwise().mean();
  const double var = D.array().square().mean();
  Eigen::VectorXd rho(T);
  for (int l = 0; l < T; ++l)
    rho(l) = std::sqrt(std::max(0.0, (D.leftCols(T - l).array() * D.rightCols(T - l).array()).mean() / var));
  Eigen::MatrixXd C(T, T);
  for (int i = 0; i < T; ++i)
    for (int j = 0; j < T; ++j) C(i, j) = rho(std::abs(i - j));
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
  const Eigen::MatrixXd L = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  slam::Rng rng(7, 0, "null");
  std::vector<double> null_means;
  for (int trial = 0; trial < 400; ++trial) {
    double m = 0.0;
    for (int b = 0; b < 3; ++b) {
      Eigen::MatrixXd Z(T, dof * runs);
      for (int c = 0; c < Z.cols(); ++c)
        for (int k = 0; k < T; ++k) Z(k, c) = rng.normal();
      const Eigen::MatrixXd E = L * Z;  // column r * dof + d: component d of run r
      Eigen::MatrixXd nees = Eigen::MatrixXd::Zero(runs, T);
      for (int r = 0; r < runs; ++r)
        for (int d = 0; d < dof; ++d) nees.row(r) += E.col(r * dof + d).array().square().matrix().transpose();
      m += fractionInBand(nees, lo, hi) / 3.0;
    }
    null_means.push_back(m);
  }
  std::sort(null_means.begin(), null_means.end());
  const double q01 = null_means[static_cast<std::size_t>(0.01 * null_means.size())];
  std::printf("frames in band, mean over the three seeds: %.3f; its null 1%% / 50%% quantiles %.3f / %.3f\n", mean_fraction,
              q01, null_means[null_means.size() / 2]);
  CHECK(mean_fraction >= q01);
}

}  // namespace

TEST_CASE("vislam consistency over 150 runs: anchored inverse-depth SLAM has the NEES of a consistent filter", "[vislam][statistical][slow]") {
  checkConsistentNees(VislamLandmarks::AnchoredInverseDepth);
}

TEST_CASE("vislam consistency over 150 runs: XYZ SLAM in the invariant form has the NEES of a consistent filter", "[vislam][statistical][slow]") {
  checkConsistentNees(VislamLandmarks::Xyz);
}
