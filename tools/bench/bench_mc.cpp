// Monte Carlo throughput (runs/s) of the default scenario (scenarios/room_walkers.yaml, 20 s,
// 601 frames a run): `runBatch` of 8 runs with every file written, with one worker thread
// (the baseline) and with two. The ratio is the parallel speed-up (the target: at
// least 1.8 on two cores); `slambot mc` does exactly this plus its progress line.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "ratio_reporter.hpp"
#include "sim/montecarlo.hpp"
#include "sim/scenario_loader.hpp"

namespace {

constexpr int kRuns = 8;

const sim::Scenario& walkers() {
  static const sim::Scenario s = [] {
    sim::LoadResult r = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml");
    if (!r.ok()) std::abort();
    return *r.scenario;
  }();
  return s;
}

void BM_BatchJobs(benchmark::State& state) {
  const std::string out =
      (std::filesystem::temp_directory_path() / ("slambot_bench_mc_" + std::to_string(state.range(0)))).string();
  for (auto _ : state) {
    sim::BatchOptions o;
    o.out = out;
    o.runs = kRuns;
    o.jobs = static_cast<int>(state.range(0));
    o.force = true;
    benchmark::DoNotOptimize(sim::runBatch(walkers(), o));
  }
  std::filesystem::remove_all(out);
  state.SetItemsProcessed(state.iterations() * kRuns);
}

}  // namespace

BENCHMARK(BM_BatchJobs)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(5.0);

int main(int argc, char** argv) { return slambot_bench::runWithRatios(argc, argv, "BM_BatchJobs/1/min_time:5.000/real_time"); }
