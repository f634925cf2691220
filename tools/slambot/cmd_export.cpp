// `slambot export`: a scenario as a dataset in EuRoC MAV, TUM RGB-D or KITTI odometry layout
// (sim/export/dataset_export.hpp, docs/export.md); this file parses and prints.
#include <cstdio>

#include "cli_common.hpp"
#include "sim/export/dataset_export.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario.hpp"

namespace {

struct ExportArgs {
  std::string file, out, format, frames, sequence = "00";
  std::vector<std::string> overrides;
  long long seed = -1, run = 0;
  bool force = false;
};

int runExport(const ExportArgs& a) {
  sim::DatasetFormat format;
  if (!sim::parseDatasetFormat(a.format, &format))
    throw std::invalid_argument("--format '" + a.format + "': expected euroc, tum-rgbd or kitti");
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s)) return cli::kExitBadInput;
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  sim::checkOutputTarget(a.out, a.force);
  sim::ExportOptions o;
  o.out = a.out;
  o.overwrite = a.force;
  o.format = format;
  o.run = static_cast<std::uint64_t>(a.run);
  o.sequence = a.sequence;
  o.end = s.frameCount();
  if (!a.frames.empty()) cli::parseFrameRange(a.frames, s.frameCount(), &o.first, &o.end);
  cli::Progress progress("export " + s.name + " (" + a.format + "): frame");
  o.progress = [&](int done, int total) { progress(done, total); };
  const sim::ExportOutcome r = sim::exportDataset(s, o);
  std::printf("scenario      %s (hash %s, seed %llu, run %lld)\n", s.name.c_str(), r.scenario_hash.c_str(),
              static_cast<unsigned long long>(s.seed), a.run);
  std::printf("exported      %s: frames %d to %d (%d)%s", a.format.c_str(), o.first, o.end - 1, r.frames,
              r.stereo ? ", stereo" : ", mono");
  if (r.imu_samples > 0) std::printf(", %lld IMU samples", static_cast<long long>(r.imu_samples));
  std::printf("\n");
  for (const std::string& n : r.notes) std::printf("note          %s\n", n.c_str());
  std::printf("written       %s/ (export.json: frames and transforms; slambot/: truth for slambot eval)\n",
              a.out.c_str());
  return cli::kExitOk;
}

const cli::RegisterCommand kExport(27, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<ExportArgs>();
  CLI::App* c = app.add_subcommand(
      "export", "Write a scenario as a dataset (EuRoC, TUM RGB-D or KITTI layout) for other SLAM systems");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--format", a->format, "Dataset layout: euroc, tum-rgbd or kitti")->required();
  c->add_option("--out", a->out, "Output folder (must not exist unless --force)")->required()->check(cli::kFolderName);
  c->add_option("--run", a->run, "Run index of the random streams (as in a Monte Carlo batch)")->check(cli::kSeedRange);
  c->add_option("--seed", a->seed, "Seed replacing the scenario's seed")->check(cli::kSeedRange);
  c->add_option("--frames", a->frames, "Frames A:B to export, A included, B not (default: all)");
  c->add_option("--sequence", a->sequence, "KITTI: the sequence folder name (default 00)");
  c->add_option("--set", a->overrides, "Override a value: key.path=value (repeatable)");
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  return [a, c]() { return *c ? runExport(*a) : -1; };
});

}  // namespace
