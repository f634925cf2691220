// The whole image pipeline per frame: a run of 2 s (61 frames at 640 x 480) in image mode,
// i.e. world step, rendering (colour, depth and id), grey conversion, the front end's active
// search in the map's predicted regions plus detection, the estimator and the truth of every
// measurement, for MonoSLAM in room_static and MonoSLAMBOT in room_walkers. Baseline in the
// same run: rendering the same frames alone (all three passes). The projection-sensor runs
// of the same scenarios are listed for comparison. Items are frames, so items/s are frames
// per second. Wall-clock time: llvmpipe rasterises on its own threads.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "ratio_reporter.hpp"
#include "render/gl/gl_renderer.hpp"
#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"

namespace {

sim::Scenario load(const std::string& file, const std::vector<std::string>& overrides) {
  sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/" + file, overrides);
  if (!lr.ok()) std::abort();
  return *lr.scenario;
}

void BM_RenderAlone(benchmark::State& state) {
  const sim::Scenario s = load("room_static.yaml", {"duration=2"});
  std::vector<render::Scene> scenes;
  sim::Simulation run(s, 0);
  while (!run.done()) {
    const sim::SimFrame& f = run.step();
    scenes.push_back(run.world().scene(s.camera.intrinsics, f.camera.T_wc));
  }
  render::GlRendererOptions o;
  o.texture_seed = s.seed;
  render::GlRenderer r(s.camera.intrinsics, sim::Simulation(s, 0).world().staticSolids(), o);
  render::RenderedImage img;
  std::size_t k = 0;
  for (auto _ : state) {
    r.render(scenes[k++ % scenes.size()], &img);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void runBench(benchmark::State& state, const char* file, std::vector<std::string> overrides) {
  overrides.push_back("duration=2");
  const sim::Scenario s = load(file, overrides);
  std::int64_t frames = 0;
  for (auto _ : state) {
    const sim::RunResult r = sim::runEstimator(s, sim::RunOptions{});
    if (r.diverged) state.SkipWithError("the filter diverged");
    frames += static_cast<std::int64_t>(r.frames.size());
    benchmark::DoNotOptimize(r.frames.data());
  }
  state.SetItemsProcessed(frames);
}

void BM_ImageMonoSlamRoomStatic(benchmark::State& state) { runBench(state, "room_static.yaml", {"sensor.type=image"}); }
void BM_ImageMonoSlamBotWalkers(benchmark::State& state) {
  runBench(state, "room_walkers.yaml", {"sensor.type=image", "estimator.type=monoslambot"});
}
void BM_ProjectionMonoSlamRoomStatic(benchmark::State& state) { runBench(state, "room_static.yaml", {}); }
void BM_ProjectionMonoSlamBotWalkers(benchmark::State& state) {
  runBench(state, "room_walkers.yaml", {"estimator.type=monoslambot"});
}

}  // namespace

BENCHMARK(BM_RenderAlone)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ImageMonoSlamRoomStatic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ImageMonoSlamBotWalkers)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProjectionMonoSlamRoomStatic)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProjectionMonoSlamBotWalkers)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_RenderAlone/real_time"); }
