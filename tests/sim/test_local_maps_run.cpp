// MonoSLAM in bounded local maps driven through the run loop (estimator.local_maps,
// docs/localmaps.md): maps close at max_features, the camera estimate carried through the base
// frames stays where the truth is, re-observed features are fused (joined), the chain and the
// reopened maps work (base_frames), the run folder's files and their determinism, and the
// schema's refusals.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"

namespace {

sim::Scenario load(const std::string& file, const std::vector<std::string>& overrides) {
  const sim::LoadResult lr = sim::loadScenarioFile(SLAMBOT_SOURCE_DIR "/scenarios/" + file, overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.ok());
  return *lr.scenario;
}

struct Figures {
  double mean_pose_nees = 0.0;  // over the frames after the first closing
  double max_position_error = 0.0;
  int frames = 0;
};

Figures figures(const sim::RunResult& r, int from_frame) {
  Figures f;
  double sum = 0.0;
  for (const sim::FrameMetrics& m : r.frames) {
    if (m.frame < from_frame || !std::isfinite(m.nees_pose)) continue;
    sum += m.nees_pose;
    ++f.frames;
  }
  for (std::size_t i = 0; i < r.estimate.size() && i < r.truth.size(); ++i)
    f.max_position_error = std::max(f.max_position_error, (r.estimate[i].T_wc.t - r.truth[i].t).norm());
  f.mean_pose_nees = f.frames ? sum / f.frames : NAN;
  return f;
}

}  // namespace

TEST_CASE("joined local maps on the static room: maps close, the camera stays on the truth, features fuse",
          "[localmaps][scenario]") {
  // room_static cut to 12 s (360 frames), 30 features per local map, seed 1, run 0. A camera
  // composed wrongly with its base frame, or a base frame's covariance left out, shows up as a
  // pose NEES in the hundreds after the first closing; the orbit sees features again from
  // the next map, so some are fused. The position error bound (0.3 m) is loose: the local maps
  // after the first drift in scale (docs/localmaps.md sec. 8), a wrong composition is metres off.
  const sim::Scenario s = load("room_static.yaml", {"duration=12", "estimator.local_maps={method: joined, max_features: 30}"});
  const sim::RunResult r = sim::runEstimator(s, {});
  REQUIRE_FALSE(r.diverged);
  REQUIRE(r.local_maps);
  const sim::LocalMapsResult& lm = *r.local_maps;
  INFO("local maps " << lm.maps.size() << ", base frames " << lm.base_frames.size() << ", features " << lm.features.size());
  CHECK(lm.maps.size() >= 4);
  // Every closed map adds its end pose, and the open one is joined into the reported copy.
  CHECK(lm.base_frames.size() == lm.maps.size() + 1);
  int first_close = -1;
  for (const auto& m : lm.maps)
    if (m.closed_frame >= 0 && (first_close < 0 || m.closed_frame < first_close)) first_close = m.closed_frame;
  REQUIRE(first_close > 0);
  const Figures f = figures(r, first_close);
  INFO("mean pose NEES after frame " << first_close << ": " << f.mean_pose_nees << " over " << f.frames
                                     << " frames; largest position error " << f.max_position_error << " m");
  CHECK(f.mean_pose_nees < 20.0);
  CHECK(f.max_position_error < 0.3);
  int fused = 0;
  for (const auto& g : lm.features) fused += g.maps_seen > 1;
  CHECK(fused > 0);
  // Base frames are each scored against the true camera pose of their frame.
  double sum = 0.0;
  int n = 0;
  for (std::size_t i = 1; i < lm.base_frame_nees.size(); ++i)
    if (std::isfinite(lm.base_frame_nees[i])) sum += lm.base_frame_nees[i], ++n;
  REQUIRE(n == static_cast<int>(lm.base_frames.size()) - 1);
  INFO("mean base-frame NEES " << sum / n);
  CHECK(sum / n < 30.0);
  // The per-frame map is the current local map only: bounded by max_features.
  for (const sim::FrameMetrics& m : r.frames) CHECK(m.landmarks <= 30);
  // feature_init counts every map's initialisations, the joined (released) maps' too: each
  // closed map reached 30 mapped features, all started in it but map 0's 10 target points.
  int closed = 0;
  for (const auto& m : lm.maps) closed += m.closed_frame >= 0;
  const slam::FeatureInitCounts& init = r.feature_init;
  INFO("closed maps " << closed << ", features started " << init.started << ", first updates " << init.first_updates);
  REQUIRE(init.valid);
  CHECK(init.started >= 20 + 30 * (closed - 1));
  CHECK(init.first_updates <= init.started);
  CHECK(init.first_updates >= 20 + 30 * (closed - 1) - init.lost_in_init);
}

TEST_CASE("base-frame local maps on the static room: the chain grows and the camera follows it",
          "[localmaps][scenario]") {
  const sim::Scenario s =
      load("room_static.yaml", {"duration=12", "estimator.local_maps={method: base_frames, max_features: 30}"});
  const sim::RunResult r = sim::runEstimator(s, {});
  REQUIRE_FALSE(r.diverged);
  REQUIRE(r.local_maps);
  const sim::LocalMapsResult& lm = *r.local_maps;
  INFO("local maps " << lm.maps.size() << ", base frames " << lm.base_frames.size());
  CHECK(lm.maps.size() >= 3);
  // One base frame per map, whether or not maps were reopened.
  CHECK(lm.base_frames.size() == lm.maps.size());
  int first_close = -1;
  for (const auto& m : lm.maps)
    if (m.closed_frame >= 0 && (first_close < 0 || m.closed_frame < first_close)) first_close = m.closed_frame;
  const Figures f = figures(r, std::max(first_close, 0));
  INFO("mean pose NEES " << f.mean_pose_nees << ", largest position error " << f.max_position_error);
  CHECK(f.mean_pose_nees < 20.0);
  CHECK(f.max_position_error < 0.3);
  // Each later base frame's covariance grows along the chain (it contains its parent's).
  for (std::size_t i = 1; i < lm.base_frames.size(); ++i) {
    const auto& b = lm.base_frames[i];
    const auto& p = lm.base_frames[static_cast<std::size_t>(b.parent)];
    CHECK(b.P.trace() >= p.P.trace());
  }
}

TEST_CASE("local-map runs are deterministic", "[localmaps][scenario]") {
  const sim::Scenario s = load("room_static.yaml", {"duration=5", "estimator.local_maps={method: joined, max_features: 25}"});
  const sim::RunResult a = sim::runEstimator(s, {});
  const sim::RunResult b = sim::runEstimator(s, {});
  REQUIRE(a.local_maps);
  REQUIRE(b.local_maps);
  REQUIRE(a.local_maps->features.size() == b.local_maps->features.size());
  for (std::size_t i = 0; i < a.local_maps->features.size(); ++i) {
    CHECK(a.local_maps->features[i].p_g == b.local_maps->features[i].p_g);
    CHECK(a.local_maps->features[i].P == b.local_maps->features[i].P);
  }
  REQUIRE(a.estimate.size() == b.estimate.size());
  for (std::size_t i = 0; i < a.estimate.size(); ++i) CHECK(a.estimate[i].P_pose == b.estimate[i].P_pose);
}

TEST_CASE("the scenario schema checks estimator.local_maps", "[localmaps][unit]") {
  const std::string path = SLAMBOT_SOURCE_DIR "/scenarios/room_static.yaml";
  auto errors = [&](const std::vector<std::string>& o) {
    const sim::LoadResult lr = sim::loadScenarioFile(path, o);
    std::string all;
    for (const auto& e : lr.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(errors({"estimator.local_maps={method: joined, max_features: 50}"}).empty());
  const std::string bot = errors({"estimator.type=monoslambot", "estimator.local_maps={method: joined, max_features: 50}"});
  CHECK(bot.find("estimator.local_maps") != std::string::npos);
  CHECK(bot.find("monoslam") != std::string::npos);
  CHECK(errors({"estimator.local_maps={method: joined}"}).find("max_features") != std::string::npos);
  CHECK(errors({"estimator.local_maps={method: joint, max_features: 50}"}).find("did you mean 'joined'") != std::string::npos);
  CHECK(errors({"estimator.local_maps={method: joined, max_features: 2}"}).find("max_features") != std::string::npos);
}

TEST_CASE("corridor_loop: local maps close along the corridor and the run folder has the global map files",
          "[localmaps][scenario]") {
  // The first 16 s of scenarios/corridor_loop.yaml (joined, 100 features a map; seed 1, run 0):
  // at least two maps close, the current map never exceeds 100 features, and the three files
  // of the global map are written with one row per base frame, feature and local-map feature.
  const sim::Scenario s = load("corridor_loop.yaml", {"duration=16"});
  const sim::RunResult r = sim::runEstimator(s, {});
  REQUIRE_FALSE(r.diverged);
  REQUIRE(r.local_maps);
  CHECK(r.local_maps->maps.size() >= 3);
  for (const sim::FrameMetrics& m : r.frames) CHECK(m.landmarks <= 100);
  const std::string dir = std::filesystem::temp_directory_path().string() + "/slambot_test_localmaps_run";
  std::filesystem::remove_all(dir);
  sim::writeRunDirectory(s, r, dir, false);
  auto lines = [&](const std::string& f) {
    std::ifstream in(dir + "/" + f);
    int n = 0;
    for (std::string l; std::getline(in, l);) ++n;
    return n - 1;  // header
  };
  CHECK(lines("global_base_frames.csv") == static_cast<int>(r.local_maps->base_frames.size()));
  CHECK(lines("global_features.csv") == static_cast<int>(r.local_maps->features.size()));
  std::size_t local = 0;
  for (const auto& m : r.local_maps->maps) local += m.summary.ids.size();
  CHECK(lines("local_maps.csv") == static_cast<int>(local));
  std::ifstream sj(dir + "/summary.json");
  const std::string text((std::istreambuf_iterator<char>(sj)), std::istreambuf_iterator<char>());
  CHECK(text.find("\"local_maps\"") != std::string::npos);
  std::filesystem::remove_all(dir);
}
