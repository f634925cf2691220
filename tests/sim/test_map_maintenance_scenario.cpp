// Scenario tests of map maintenance (docs/classification.md, section 6; docs/results.md, "Map
// maintenance in forward motion"): in scenarios/forward_walker.yaml MonoSLAMBOT keeps fusing
// at least 12 features a frame, where without map maintenance (given-up candidates never
// re-opened, no target count, no forgetting, the settings before issue 17) the map starves
// from about the 6th second on. Every size and seed is stated.
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

namespace {

sim::Scenario load(const std::vector<std::string>& overrides) {
  const sim::LoadResult lr =
      sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/forward_walker.yaml", overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.scenario);
  return *lr.scenario;
}

struct Starvation {
  long long frames = 0, fed = 0;  // run-frames, and those fusing >= 12 features
  double worst_run = 1.0;         // the lowest share of one run
  sim::AneesAccumulator pose{6, 0.95};
};

Starvation runBatch(const sim::Scenario& s, int runs) {
  Starvation b;
  for (int run = 0; run < runs; ++run) {
    sim::RunOptions ro;
    ro.run = static_cast<std::uint64_t>(run);
    const sim::RunResult r = sim::runEstimator(s, ro);
    REQUIRE_FALSE(r.diverged);
    long long fed = 0;
    for (const auto& m : r.frames) {
      fed += m.matched >= 12 ? 1 : 0;
      b.pose.add(m.frame, run, m.nees_pose);
    }
    b.frames += static_cast<long long>(r.frames.size());
    b.fed += fed;
    b.worst_run = std::min(b.worst_run, static_cast<double>(fed) / static_cast<double>(r.frames.size()));
  }
  return b;
}

// The settings before map maintenance (issue 17): what main's code did on this scene.
const std::vector<std::string> kWithout = {"estimator.target_visible=0", "estimator.forget_after_frames=0",
                                           "estimator.reinit_after_frames=0",
                                           "estimator.classifier.reopen_on_parallax=false"};

}  // namespace

TEST_CASE("forward_walker: MonoSLAMBOT keeps >= 12 fused features where it starved without map maintenance",
          "[monoslambot][scenario]") {
  // Runs 0 and 1 of seed 11 (the file's), 15 s each. Measured: with map maintenance every
  // frame of both runs fuses >= 12 features; without it 0.39-0.41 of the frames do (the
  // map runs dry from about frame 180, when the first view's features have gone by).
  const Starvation with = runBatch(load({}), 2);
  const Starvation without = runBatch(load(kWithout), 2);
  const double share_with = static_cast<double>(with.fed) / static_cast<double>(with.frames);
  const double share_without = static_cast<double>(without.fed) / static_cast<double>(without.frames);
  INFO("share of frames fusing >= 12: with " << share_with << " (worst run " << with.worst_run << "), without "
                                            << share_without);
  CHECK(with.worst_run >= 0.95);
  CHECK(share_without < 0.6);
}

TEST_CASE("forward_walker: >= 12 fused features in >= 95% of frames over 20 runs at two seeds", "[monoslambot][scenario][slow]") {
  // The bar, 20 runs of 15 s at seeds 11 (the file's) and 12: the pooled share of
  // run-frames fusing >= 12 features is at least 0.95 at each seed, and so is every run's
  // own share. Measured: 0.9998 and 0.9999 pooled, worst run 0.998 at both (docs/results.md).
  for (const char* seed : {"seed=11", "seed=12"}) {
    const Starvation b = runBatch(load({seed}), 20);
    const double share = static_cast<double>(b.fed) / static_cast<double>(b.frames);
    INFO(seed << ": share " << share << ", worst run " << b.worst_run);
    CHECK(share >= 0.95);
    CHECK(b.worst_run >= 0.95);
  }
}

TEST_CASE("map-maintenance keys: bad values are errors that name the key and what it expects", "[monoslambot][unit]") {
  const struct {
    const char* override_;
    const char* path;
    const char* expected;
  } cases[] = {
      {"estimator.target_visible=-1", "estimator.target_visible", "must be in [0, 2000]"},
      {"estimator.forget_after_frames=x", "estimator.forget_after_frames", "expected an integer"},
      {"estimator.reinit_after_frames=1.5", "estimator.reinit_after_frames", "expected an integer"},
      {"estimator.classifier.reopen_on_parallax=3", "estimator.classifier.reopen_on_parallax", "expected true or false"},
      {"estimator.classifier.reopen_after_frames=-2", "estimator.classifier.reopen_after_frames", "must be >= 0"},
  };
  for (const auto& c : cases) {
    INFO(c.override_);
    const sim::LoadResult lr =
        sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/forward_walker.yaml", {c.override_});
    REQUIRE(lr.errors.size() == 1);
    CHECK(lr.errors[0].path == c.path);
    CHECK(lr.errors[0].message.find(c.expected) != std::string::npos);
    CHECK_FALSE(lr.scenario.has_value());
  }
}
