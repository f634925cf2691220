// Off-screen rendering throughput (frames/s) at the room scene's 640 x 480: colour alone,
// colour + depth, colour + depth + id, against a baseline measured in the same run: the same
// passes with the camera turned to the empty sky, i.e. clearing, reading back and converting
// the buffers with nothing to rasterise. The projection sensor on the same frames is listed
// for comparison. Wall-clock time (UseRealTime): llvmpipe rasterises on its own threads,
// which the main thread's CPU time would not count.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "ratio_reporter.hpp"
#include "render/gl/gl_renderer.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"

namespace {

struct Room {
  sim::Scenario scenario;
  std::vector<render::Solid> statics;
  std::vector<render::Scene> scenes;  // frames 0, 10, ..., 590 of room_walkers
};

const Room& room() {
  static const Room r = [] {
    Room out;
    sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml");
    if (!lr.ok()) std::abort();
    out.scenario = *lr.scenario;
    sim::Simulation run(out.scenario, 0);
    out.statics = run.world().staticSolids();
    while (!run.done()) {
      const sim::SimFrame& f = run.step();
      if (f.index % 10 == 0) out.scenes.push_back(run.world().scene(out.scenario.camera.intrinsics, f.camera.T_wc));
    }
    return out;
  }();
  return r;
}

render::GlRenderer& renderer() {
  static render::GlRenderer r = [] {
    render::GlRendererOptions o;
    o.texture_seed = room().scenario.seed;
    return render::GlRenderer(room().scenario.camera.intrinsics, room().statics, o);
  }();
  return r;
}

void renderBench(benchmark::State& state, render::RenderPasses passes, bool sky) {
  const Room& rm = room();
  render::GlRenderer& r = renderer();
  render::RenderedImage img;
  std::vector<render::Scene> scenes = rm.scenes;
  if (sky)
    for (render::Scene& s : scenes) {
      // Above the walls (2.5 m), optical axis straight up (camera x, y, z = world x, y, z):
      // nothing within the view.
      s.T_wc.R.setIdentity();
      s.T_wc.t.z() = 3.0;
    }
  for (const render::Scene& s : scenes) r.render(s, &img, passes);  // textures of every object built
  std::size_t k = 0;
  for (auto _ : state) {
    r.render(scenes[k++ % scenes.size()], &img, passes);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["width"] = img.width;
  state.counters["height"] = img.height;
}

void BM_RenderSkyAllPasses(benchmark::State& state) { renderBench(state, {true, true, true}, true); }
void BM_RenderColour(benchmark::State& state) { renderBench(state, {true, false, false}, false); }
void BM_RenderColourDepth(benchmark::State& state) { renderBench(state, {true, true, false}, false); }
void BM_RenderColourDepthId(benchmark::State& state) { renderBench(state, {true, true, true}, false); }

void BM_ProjectionSensor(benchmark::State& state) {
  const Room& rm = room();
  render::ProjectionSensor sensor(sim::projectionOptions(rm.scenario.sensor));
  slam::Rng n(1, 0, "noise"), d(1, 0, "dropout"), o(1, 0, "outliers");
  std::size_t k = 0;
  for (auto _ : state) {
    slam::Frame f = sensor.measure(rm.scenes[k++ % rm.scenes.size()], {&n, &d, &o});
    benchmark::DoNotOptimize(f.features.data());
  }
  state.SetItemsProcessed(state.iterations());
}

}  // namespace

BENCHMARK(BM_RenderSkyAllPasses)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderColour)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderColourDepth)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RenderColourDepthId)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ProjectionSensor)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  std::printf("renderer: %s\n", renderer().glDescription().c_str());
  return slambot_bench::runWithRatios(argc, argv, "BM_RenderSkyAllPasses/real_time");
}
