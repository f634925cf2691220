// Image front end throughput (frames/s) at 640 x 480 with up to 100 live features: active
// search (NCC in the default 10 px window, plus detection in free cells) and KLT, on 30
// consecutive rendered frames of room_static played forwards and backwards, so that every
// step is between neighbouring frames. Baseline measured in the same run: Shi-Tomasi
// detection of 100 corners on the frame alone (cv::goodFeaturesToTrack), the cost any
// detector-based front end pays per frame.
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "ratio_reporter.hpp"
#include "render/gl/gl_renderer.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "slam/frontend/feature_frontend.hpp"

namespace {

const std::vector<slam::GrayImage>& frames() {
  static const std::vector<slam::GrayImage> out = [] {
    std::vector<slam::GrayImage> g;
    sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml");
    if (!lr.ok()) std::abort();
    const sim::Scenario& s = *lr.scenario;
    sim::Simulation run(s, 0);
    render::GlRendererOptions o;
    o.texture_seed = s.seed;
    render::GlRenderer r(s.camera.intrinsics, run.world().staticSolids(), o);
    for (int k = 0; k < 30; ++k) {
      const sim::SimFrame& f = run.step();
      const render::RenderedImage img = r.render(run.world().scene(s.camera.intrinsics, f.camera.T_wc), {true, false, false});
      cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.rgb.data())), grey;
      cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
      slam::GrayImage gi;
      gi.width = img.width;
      gi.height = img.height;
      gi.pixels.assign(grey.data, grey.data + grey.total());
      g.push_back(std::move(gi));
    }
    return g;
  }();
  return out;
}

// 0, 1, ..., 29, 28, ..., 1, 0, 1, ...
std::size_t pingPong(std::size_t i, std::size_t n) {
  const std::size_t p = i % (2 * n - 2);
  return p < n ? p : 2 * n - 2 - p;
}

void BM_ShiTomasiBaseline(benchmark::State& state) {
  const std::vector<slam::GrayImage>& g = frames();
  std::size_t i = 0;
  std::vector<cv::Point2f> corners;
  for (auto _ : state) {
    const slam::GrayImage& img = g[pingPong(i++, g.size())];
    const cv::Mat m(img.height, img.width, CV_8UC1, const_cast<std::uint8_t*>(img.pixels.data()));
    cv::goodFeaturesToTrack(m, corners, 100, 0.01, 10.0, cv::noArray(), 3);
    benchmark::DoNotOptimize(corners.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["corners"] = static_cast<double>(corners.size());
}

void frontEndBench(benchmark::State& state, slam::SearchMethod method) {
  const std::vector<slam::GrayImage>& g = frames();
  slam::FrontEndOptions o;
  o.method = method;
  o.max_features = 100;
  o.grid_cols = 10;  // 80 cells, so that 100 features fit (some cells hold two)
  o.grid_rows = 8;
  o.max_new_per_cell = 2;
  slam::FrontEnd fe(o);
  for (int k = 0; k < 5; ++k) fe.track(g[static_cast<std::size_t>(k)], k, k / 30.0);  // fill up
  std::size_t i = 5;
  double live = 0.0;
  for (auto _ : state) {
    const slam::Frame f = fe.track(g[pingPong(i, g.size())], static_cast<int>(i), i / 30.0);
    ++i;
    live += static_cast<double>(f.features.size());
    benchmark::DoNotOptimize(f.features.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["features"] = live / static_cast<double>(state.iterations());
}

void BM_FrontEndActive(benchmark::State& state) { frontEndBench(state, slam::SearchMethod::kActive); }
void BM_FrontEndKlt(benchmark::State& state) { frontEndBench(state, slam::SearchMethod::kKlt); }

}  // namespace

BENCHMARK(BM_ShiTomasiBaseline)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrontEndActive)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FrontEndKlt)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_ShiTomasiBaseline/real_time"); }
