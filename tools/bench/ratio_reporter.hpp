#pragma once
// Console reporter that also prints each benchmark's time as a ratio to a baseline measured
// in the same run, so figures compare across machines. The baseline of "BM_X/..." is the
// benchmark named by kBaseline in the program.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>

namespace slambot_bench {

class RatioReporter : public benchmark::ConsoleReporter {
 public:
  explicit RatioReporter(std::string baseline) : baseline_(std::move(baseline)) {}

  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Iteration || r.error_occurred) continue;
      const auto items = r.counters.find("items_per_second");
      // In seconds: benchmarks of one program may report in different time units.
      rows_.push_back({r.benchmark_name(), r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit),
                       items != r.counters.end() ? static_cast<double>(items->second) : 0.0});
    }
  }

  void Finalize() override {
    ConsoleReporter::Finalize();
    double base = 0.0, base_items = 0.0;
    for (const Row& r : rows_)
      if (r.name == baseline_) base = r.time, base_items = r.items_per_second;
    if (base <= 0.0) {
      std::printf("\n(baseline %s not run: no ratios)\n", baseline_.c_str());
      return;
    }
    std::printf("\nRatios to the baseline %s measured in this run:\n", baseline_.c_str());
    // With throughputs on both sides the ratio is of items per second (higher is faster);
    // otherwise of time per iteration (higher is slower).
    std::printf("%-44s %16s %14s\n", "benchmark", "items/s", "ratio");
    for (const Row& r : rows_) {
      if (base_items > 0.0 && r.items_per_second > 0.0)
        std::printf("%-44s %16.4g %14.4f  (throughput / baseline)\n", r.name.c_str(), r.items_per_second,
                    r.items_per_second / base_items);
      else
        std::printf("%-44s %16s %14.4f  (time / baseline)\n", r.name.c_str(), "-", r.time / base);
    }
  }

 private:
  struct Row {
    std::string name;
    double time;
    double items_per_second;
  };
  std::string baseline_;
  std::vector<Row> rows_;
};

/// main() body: run the registered benchmarks with the ratio reporter.
inline int runWithRatios(int argc, char** argv, const std::string& baseline) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter(baseline);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}

}  // namespace slambot_bench
