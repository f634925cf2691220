// Moving-object detection on rendered images of the handshake scenario (a hand-held camera held
// still, 0.3 deg of hand-shake rotation, a person crossing the room), scored per pixel against
// the renderer's id buffer (changedetection.net definitions: precision TP / (TP + FP), recall
// TP / (TP + FN), F = 2 TP / (2 TP + FP + FN) over the scored frames): the GMM alone and with
// the ICM-labelled MRF, each without and with motion compensation by the rotation homography of
// the true camera motion (the known_camera setting): (a) the model resampled into each new view
// (BackgroundGmm::warp), (b) each frame brought into the first frame's view (warpImage), the
// model run there and the mask brought back (warpLabels).
#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cstdio>

#include "render/gl/gl_renderer.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "slam/detection/background_gmm.hpp"
#include "slam/detection/motion_compensation.hpp"
#include "slam/detection/mrf_labelling.hpp"

using namespace slam::detection;

namespace {

struct PixelScore {
  double tp = 0, fp = 0, fn = 0;
  double f() const { return 2 * tp / (2 * tp + fp + fn); }
  double precision() const { return tp / (tp + fp); }
  double recall() const { return tp / (tp + fn); }
};

// Variants: 0 GMM, 1 GMM + ICM, 2 model warped, 3 model warped + ICM, 4 reference view,
// 5 reference view + ICM.
constexpr int kVariants = 6;
std::array<PixelScore, kVariants> scoreRun(const sim::Scenario& s, int run, int frames, int first_scored) {
  sim::Simulation sim(s, static_cast<std::uint64_t>(run));
  render::GlRendererOptions o;
  o.texture_seed = s.seed;
  render::GlRenderer r(s.camera.intrinsics, sim.world().staticSolids(), o);
  const Eigen::Matrix3d K = s.camera.intrinsics.K();
  BackgroundGmm plain, warped, reference;
  MrfOptions mrf;
  std::array<PixelScore, kVariants> score;
  Eigen::Matrix3d R_wc_prev = Eigen::Matrix3d::Identity(), R_wc_ref = Eigen::Matrix3d::Identity();
  for (int k = 0; k < frames; ++k) {
    const sim::SimFrame& f = sim.step();
    const render::RenderedImage img = r.render(sim.world().scene(s.camera.intrinsics, f.camera.T_wc));
    ImageU8 colour(img.width, img.height, 3);
    colour.data = img.rgb;
    if (k > 0) warped.warp(rotationHomography(K, f.camera.T_wc.R.transpose() * R_wc_prev));
    R_wc_prev = f.camera.T_wc.R;
    if (k == 0) R_wc_ref = f.camera.T_wc.R;
    // x_cur = H_cur_ref x_ref for a point at infinity; R_cur_ref = R_wc_cur^T R_wc_ref.
    const Eigen::Matrix3d H_cur_ref = rotationHomography(K, f.camera.T_wc.R.transpose() * R_wc_ref);
    BackgroundCosts c_plain, c_warped, c_ref;
    std::array<LabelImage, kVariants> masks;
    masks[0] = plain.apply(colour, &c_plain);
    masks[2] = warped.apply(colour, &c_warped);
    const LabelImage ref_mask = reference.apply(warpImage(colour, H_cur_ref), &c_ref);
    masks[1] = labelIcm(dataTerm(c_plain, mrf), mrf);
    masks[3] = labelIcm(dataTerm(c_warped, mrf), mrf);
    const Eigen::Matrix3d H_ref_cur = H_cur_ref.inverse();
    masks[4] = warpLabels(ref_mask, H_ref_cur);
    masks[5] = warpLabels(labelIcm(dataTerm(c_ref, mrf), mrf), H_ref_cur);
    if (k < first_scored) continue;
    for (std::size_t p = 0; p < img.id.size(); ++p) {
      const bool object = render::surfaceObject(img.id[p]) >= 0;
      for (int v = 0; v < kVariants; ++v) {
        const bool fg = masks[v].labels[p] != 0;
        score[v].tp += fg && object;
        score[v].fp += fg && !object;
        score[v].fn += !fg && object;
      }
    }
  }
  return score;
}

sim::Scenario handshake() {
  sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/handshake.yaml");
  REQUIRE(lr.ok());
  return *lr.scenario;
}

const char* const kNames[] = {"GMM", "GMM+ICM", "model warped", "model warped+ICM", "reference view", "reference view+ICM"};

}  // namespace

TEST_CASE("rendered handshake: compensation in a reference view and the MRF raise the pixel F-measure", "[scenario][detection]") {
  // Run 0, frames 0-89 (3 s at 30 fps), scored from frame 40 (the model has learnt the room).
  const auto s = scoreRun(handshake(), 0, 90, 40);
  for (int v = 0; v < kVariants; ++v)
    UNSCOPED_INFO(kNames[v] << ": F " << s[v].f() << " precision " << s[v].precision() << " recall " << s[v].recall());
  CHECK(s[0].tp + s[0].fn > 1e5);  // the walker is in view
  // Measured: F 0.362 (GMM), 0.371 (+ICM); model warped 0.368, 0.380; reference view 0.560,
  // 0.580 (the 10-run figures of the [slow] test below are in docs/results.md).
  CHECK(s[4].f() > s[0].f() + 0.1);
  CHECK(s[5].f() > s[4].f());
  CHECK(s[1].f() > s[0].f());
}

TEST_CASE("rendered handshake over 10 runs: pixel F-measure with and without compensation and MRF", "[slow][detection]") {
  // Runs 0-9 (seed 3, the scenario's), 300 frames each, scored from frame 60. Prints per run and
  // the mean with a 95 % t interval (t(9) = 2.262) of each variant and of the paired differences
  // (measured in docs/results.md: reference view - none +0.388 +- 0.008, ICM +0.017 +- 0.001).
  const sim::Scenario sc = handshake();
  const int runs = 10;
  std::vector<std::array<PixelScore, kVariants>> all;
  for (int run = 0; run < runs; ++run) {
    all.push_back(scoreRun(sc, run, 300, 60));
    std::printf("run %d:", run);
    for (int v = 0; v < kVariants; ++v) std::printf("  %s F %.4f (P %.4f R %.4f)", kNames[v], all.back()[v].f(),
                                             all.back()[v].precision(), all.back()[v].recall());
    std::printf("\n");
  }
  auto interval = [&](auto value) {
    double m = 0, m2 = 0;
    for (const auto& a : all) m += value(a);
    m /= runs;
    for (const auto& a : all) m2 += (value(a) - m) * (value(a) - m);
    const double half = 2.262 * std::sqrt(m2 / (runs - 1) / runs);
    return std::pair{m, half};
  };
  for (int v = 0; v < kVariants; ++v) {
    const auto [m, h] = interval([v](const auto& a) { return a[v].f(); });
    std::printf("%-16s F %.4f +- %.4f\n", kNames[v], m, h);
  }
  const auto [dw, hw] = interval([](const auto& a) { return a[2].f() - a[0].f(); });
  const auto [dr, hr] = interval([](const auto& a) { return a[4].f() - a[0].f(); });
  const auto [dm, hm] = interval([](const auto& a) { return a[5].f() - a[4].f(); });
  const auto [dm0, hm0] = interval([](const auto& a) { return a[1].f() - a[0].f(); });
  std::printf("model warped - none        %.4f +- %.4f\nreference view - none      %.4f +- %.4f\n"
              "ICM - none (reference)     %.4f +- %.4f\nICM - none (uncompensated) %.4f +- %.4f\n",
              dw, hw, dr, hr, dm, hm, dm0, hm0);
  CHECK(dr - hr > 0.0);
  CHECK(dm - hm > 0.0);
}
