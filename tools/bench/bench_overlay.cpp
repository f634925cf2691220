// Overlay drawing throughput (frames/s) on a rendered 640 x 480 frame with 100 features, each
// with its gate ellipse, marker and id, plus the caption; and Motion-JPEG encoding and writing
// of such frames (with the bytes per frame written). Baseline
// measured in the same run: a plain copy of the RGB frame into a new buffer, which
// drawOverlay also makes before it draws.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "ratio_reporter.hpp"
#include "render/gl/gl_renderer.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "viz/overlay.hpp"
#include "viz/video_writer.hpp"

namespace {

constexpr int kW = 640, kH = 480;

// Frame 150 of room_walkers rendered at 640 x 480: real texture for the JPEG encoder.
const std::vector<std::uint8_t>& background() {
  static const std::vector<std::uint8_t> rgb = [] {
    sim::LoadResult lr = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml");
    if (!lr.ok()) std::abort();
    const sim::Scenario& s = *lr.scenario;
    sim::Simulation run(s, 0);
    render::GlRendererOptions o;
    o.texture_seed = s.seed;
    render::GlRenderer r(s.camera.intrinsics, run.world().staticSolids(), o);
    for (int k = 0; k < 150; ++k) run.step();
    const sim::SimFrame& f = run.step();
    render::RenderedImage img = r.render(run.world().scene(s.camera.intrinsics, f.camera.T_wc), {true, false, false});
    if (img.width != kW || img.height != kH) std::abort();
    return std::move(img.rgb);
  }();
  return rgb;
}

// 100 features spread over the image by the golden angle (no random numbers), every role,
// three in four measured, gate ellipses of 2 to 12 px sigma at various angles.
viz::OverlayFrame frame100() {
  viz::OverlayFrame f;
  f.width = kW;
  f.height = kH;
  f.rgb = background().data();
  f.frame = 123;
  f.t = 4.1;
  f.caption = "bench";
  const viz::FeatureRole roles[] = {viz::FeatureRole::Static,    viz::FeatureRole::Moving,      viz::FeatureRole::Candidate,
                                    viz::FeatureRole::Undecided, viz::FeatureRole::KnownTarget, viz::FeatureRole::Lost};
  for (int i = 0; i < 100; ++i) {
    const double r = std::sqrt((i + 0.5) / 100.0), a = 2.399963 * i;
    viz::OverlayFeature x;
    x.id = i;
    x.role = roles[i % 6];
    x.centre = Eigen::Vector2d(kW / 2 + 0.45 * kW * r * std::cos(a), kH / 2 + 0.45 * kH * r * std::sin(a));
    x.uv = x.centre + Eigen::Vector2d(1.5, -0.7);
    x.measured = i % 4 != 0;
    x.has_region = true;
    const double s1 = 2.0 + (i % 11), s2 = 1.0 + (i % 5), th = 0.3 * i;
    const Eigen::Vector2d v1(std::cos(th), std::sin(th)), v0(-std::sin(th), std::cos(th));
    x.S = s1 * s1 * v1 * v1.transpose() + s2 * s2 * v0 * v0.transpose();
    f.features.push_back(x);
  }
  return f;
}

void BM_CopyBaseline(benchmark::State& state) {
  const std::vector<std::uint8_t>& b = background();
  for (auto _ : state) {
    std::vector<std::uint8_t> out(b.begin(), b.end());
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_CopyBaseline)->Unit(benchmark::kMicrosecond);

void BM_Overlay100(benchmark::State& state) {
  const viz::OverlayFrame f = frame100();
  for (auto _ : state) {
    std::vector<std::uint8_t> out = viz::drawOverlay(f);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Overlay100)->Unit(benchmark::kMicrosecond);

// Encoding and writing the overlaid frame (JPEG quality 90) to a file in the temporary folder.
void BM_VideoWrite(benchmark::State& state) {
  const std::vector<std::uint8_t> img = viz::drawOverlay(frame100());
  const std::string path =
      (std::filesystem::temp_directory_path() / ("slambot_bench_overlay_" + std::to_string(::getpid()) + ".avi")).string();
  {
    viz::VideoWriter w(path, kW, kH, 30.0);
    for (auto _ : state) w.write(img);
    state.counters["bytes_per_frame"] =
        static_cast<double>(std::filesystem::file_size(w.temporaryPath())) / static_cast<double>(state.iterations());
  }  // not closed: the temporary file is removed
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_VideoWrite)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_CopyBaseline"); }
