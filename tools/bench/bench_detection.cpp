// Moving-object detection throughput (frames/s) at 640 x 480 on one core: vtest.avi (PETS 2009
// S2.L1, 768 x 576) resized to 640 x 480, colour. Every model is first run over frames 1-100;
// the timed iterations then take frames 101-300 in order (wrapping round after 200 iterations).
// Baseline measured in the same run: OpenCV's BackgroundSubtractorMOG2 (default parameters,
// shadow detection on, cv::setNumThreads(1)) on the same frames. Stages: our GMM (mask only; with
// the MRF data costs), the MRF labelling of 40 recorded data terms (every fifth frame; ICM, graph
// cut, beta 2), objects and tracking of the recorded masks, and the whole chain without MRF, with
// ICM and with graph cut.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <opencv2/videoio.hpp>

#include "ratio_reporter.hpp"
#include "slam/detection/segmentation_pipeline.hpp"

namespace {

namespace det = slam::detection;

struct Frames {
  std::vector<det::ImageU8> warmup, images;
  std::vector<det::DataTerm> terms;  // the GMM's costs of each frame after a warm-up pass
  std::vector<det::LabelImage> masks;
};

const Frames& frames() {
  static const Frames out = [] {
    Frames f;
    cv::VideoCapture cap(SLAMBOT_SOURCE_DIR "/../shared/external/video/vtest.avi");
    if (!cap.isOpened()) {
      std::fprintf(stderr, "bench_detection: cannot open ../shared/external/video/vtest.avi\n");
      std::exit(2);
    }
    cv::Mat m, r;
    for (int k = 0; k < 300 && cap.read(m); ++k) {
      cv::resize(m, r, cv::Size(640, 480), 0, 0, cv::INTER_AREA);
      det::ImageU8 img(r.cols, r.rows, 3);
      std::memcpy(img.data.data(), r.data, img.data.size());
      (k < 100 ? f.warmup : f.images).push_back(std::move(img));
    }
    if (f.images.size() != 200) std::exit(2);
    det::BackgroundGmm gmm;
    for (const det::ImageU8& img : f.warmup) gmm.apply(img);
    for (std::size_t k = 0; k < f.images.size(); ++k) {
      det::BackgroundCosts c;
      const det::LabelImage mask = gmm.apply(f.images[k], &c);
      f.masks.push_back(mask);
      if (k % 5 == 0) f.terms.push_back(det::dataTerm(c, det::MrfOptions{}));
    }
    return f;
  }();
  return out;
}

void BM_Mog2Baseline(benchmark::State& state) {
  const Frames& f = frames();
  cv::Ptr<cv::BackgroundSubtractorMOG2> mog2 = cv::createBackgroundSubtractorMOG2();
  cv::Mat fg;
  auto mat = [](const det::ImageU8& img) {
    return cv::Mat(img.height, img.width, CV_8UC3, const_cast<std::uint8_t*>(img.data.data()));
  };
  for (const det::ImageU8& img : f.warmup) mog2->apply(mat(img), fg);
  std::size_t i = 0;
  for (auto _ : state) {
    mog2->apply(mat(f.images[i++ % f.images.size()]), fg);
    benchmark::DoNotOptimize(fg.data);
  }
  state.SetItemsProcessed(state.iterations());
}

void gmmBench(benchmark::State& state, bool costs) {
  const Frames& f = frames();
  det::BackgroundGmm gmm;
  for (const det::ImageU8& img : f.warmup) gmm.apply(img);
  det::BackgroundCosts c;
  std::size_t i = 0;
  for (auto _ : state) {
    const det::LabelImage m = gmm.apply(f.images[i++ % f.images.size()], costs ? &c : nullptr);
    benchmark::DoNotOptimize(m.labels.data());
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_Gmm(benchmark::State& state) { gmmBench(state, false); }
void BM_GmmWithCosts(benchmark::State& state) { gmmBench(state, true); }

void BM_MrfIcm(benchmark::State& state) {
  const Frames& f = frames();
  // How far ICM's local minimum is above the graph cut's global one on these frames.
  double gap = 0.0;
  {
    det::GraphCutLabeller cut;
    const det::MrfOptions o;
    for (const det::DataTerm& d : f.terms) {
      const double e_cut = det::labellingEnergy(d, cut.solve(d, o), o);
      gap += (det::labellingEnergy(d, det::labelIcm(d, o), o) - e_cut) / e_cut;
    }
  }
  state.counters["energy_above_cut_pct"] = 100.0 * gap / static_cast<double>(f.terms.size());
  std::size_t i = 0;
  det::IcmReport rep;
  double sweeps = 0;
  for (auto _ : state) {
    const det::LabelImage l = det::labelIcm(f.terms[i++ % f.terms.size()], det::MrfOptions{}, &rep);
    sweeps += rep.sweeps;
    benchmark::DoNotOptimize(l.labels.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sweeps"] = sweeps / static_cast<double>(state.iterations());
}

void BM_MrfGraphCut(benchmark::State& state) {
  const Frames& f = frames();
  det::GraphCutLabeller cut;
  cut.solve(f.terms[0], det::MrfOptions{});  // builds the graph (once per image size)
  std::size_t i = 0;
  for (auto _ : state) {
    const det::LabelImage l = cut.solve(f.terms[i++ % f.terms.size()], det::MrfOptions{});
    benchmark::DoNotOptimize(l.labels.data());
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_ObjectsAndTracking(benchmark::State& state) {
  const Frames& f = frames();
  det::SegmentationPipeline p;
  std::size_t i = 0;
  double objects = 0;
  for (auto _ : state) {
    const det::FrameResult r = p.processMask(f.masks[i++ % f.masks.size()]);
    objects += static_cast<double>(r.objects.size());
    benchmark::DoNotOptimize(r.tracks.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["objects"] = objects / static_cast<double>(state.iterations());
}

void chainBench(benchmark::State& state, det::Labelling l) {
  const Frames& f = frames();
  det::PipelineOptions o;
  o.labelling = l;
  o.tracker.frame_dt = 0.1;
  det::SegmentationPipeline p(o);
  for (const det::ImageU8& img : f.warmup) p.process(img);
  std::size_t i = 0;
  for (auto _ : state) {
    const det::FrameResult r = p.process(f.images[i++ % f.images.size()]);
    benchmark::DoNotOptimize(r.tracks.data());
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_ChainGmm(benchmark::State& state) { chainBench(state, det::Labelling::kGmm); }
void BM_ChainIcm(benchmark::State& state) { chainBench(state, det::Labelling::kIcm); }
void BM_ChainGraphCut(benchmark::State& state) { chainBench(state, det::Labelling::kGraphCut); }

}  // namespace

BENCHMARK(BM_Mog2Baseline)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gmm)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GmmWithCosts)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MrfIcm)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_MrfGraphCut)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ObjectsAndTracking)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ChainGmm)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ChainIcm)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_ChainGraphCut)->Unit(benchmark::kMillisecond)->UseRealTime();

int main(int argc, char** argv) {
  cv::setNumThreads(1);  // MOG2 runs its rows in parallel otherwise; everything here is on one core
  return slambot_bench::runWithRatios(argc, argv, "BM_Mog2Baseline/real_time");
}
