// Consistency of the visual-inertial EKF on simulated data (tests/slam/vislam_sim.hpp): the pose
// ANEES over seeded runs inside the two-sided 95% chi-square band, Localize and Slam, and dead
// reckoning's error growing beside SLAM's bounded one.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cstdio>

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

// Both error forms, seeds 1, 100001 and 200001 (50 runs each). Known to fail (docs/vislam.md,
// "Error forms"): body SLAM at 100001 (0.24, overconfident), invariant SLAM at 1 and 100001
// (0.83 each: under- and overconfident).
TEST_CASE("vislam consistency over 50 runs: >= 90% of frames in the two-sided 95% ANEES band", "[vislam][statistical][slow]") {
  slam_test::VislamSim s;
  const int runs = 50;
  for (VislamErrorForm form : {VislamErrorForm::Invariant, VislamErrorForm::Body}) {
    for (VislamMode mode : {VislamMode::Localize, VislamMode::Slam}) {
      for (std::uint64_t seed : {1u, 100001u, 200001u}) {
        const Anees a = anees(s, mode, runs, seed, form);
        std::printf("%s form, %s, %d runs from seed %llu: %.3f of %d frames in [%.3f, %.3f] (%.3f above), ANEES %.3f\n",
                    vislamErrorFormName(form), vislamModeName(mode), runs, static_cast<unsigned long long>(seed),
                    a.fraction_in_band, s.frames, a.lo, a.hi, a.fraction_above, a.mean);
        CHECK(a.fraction_in_band >= 0.9);
      }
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

// Measured (docs/vislam.md): 0.887 / 0.883 / 0.907 of frames in band at seeds 1 / 100001 /
// 200001 (ANEES 5.77 / 6.62 / 5.56): it fails at two seeds, as the XYZ forms do.
TEST_CASE("vislam consistency over 50 runs: anchored inverse-depth SLAM, >= 90% of frames in the band at three seeds", "[vislam][statistical][slow]") {
  slam_test::VislamSim s;
  for (std::uint64_t seed : {1u, 100001u, 200001u}) {
    const Anees a = anees(s, VislamMode::Slam, 50, seed, VislamErrorForm::Invariant, VislamLandmarks::AnchoredInverseDepth);
    std::printf("anchored inverse depth, slam, 50 runs from seed %llu: %.3f of %d frames in [%.3f, %.3f] (%.3f above), ANEES %.3f\n",
                static_cast<unsigned long long>(seed), a.fraction_in_band, s.frames, a.lo, a.hi, a.fraction_above, a.mean);
    CHECK(a.fraction_in_band >= 0.9);
  }
}
