// `slambot validate` and `slambot simulate`.
#include <cstdio>
#include <iostream>

#include "cli_common.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulate_output.hpp"

namespace {

struct ValidateArgs {
  std::string file;
  std::vector<std::string> overrides;
};

int runValidate(const ValidateArgs& a) {
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s, /*writes=*/false)) return cli::kExitBadInput;
  std::cout << a.file << ": ok (" << s.name << ", " << s.frameCount() << " frames, " << s.world.objects.size()
            << " moving objects, ";
  for (const sim::ImuConfig& imu : s.imus) std::cout << "IMU " << imu.id << " at " << imu.rate_hz << " Hz, ";
  std::cout << "hash " << sim::scenarioHash(s) << ")\n";
  return cli::kExitOk;
}

struct SimulateArgs {
  std::string file, out;
  std::vector<std::string> overrides;
  long long seed = -1;
  bool force = false;
  bool allow_large = false;
};

int runSimulate(const SimulateArgs& a) {
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s)) return cli::kExitBadInput;
  if (s.planar) {
    std::cerr << "slambot simulate: " << a.file
              << ": a planar robot scenario (robot:) has no camera or world to simulate; use run, mc or observe\n";
    return cli::kExitBadInput;
  }
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  sim::checkOutputTarget(a.out, a.force);
  cli::checkResources("this simulation", sim::estimateSimulate(s), a.allow_large);
  sim::SimulateOptions opt;
  opt.out_dir = a.out;
  opt.overwrite = a.force;
  cli::Progress progress("simulate " + s.name + ": frame");
  opt.progress = [&](int d, int t) { progress(d, t); };
  const nlohmann::json summary = sim::simulateToDirectory(s, opt);
  const auto& m = summary["measurements"];
  const auto& nm = summary["not_measured"];
  std::printf("scenario      %s (hash %s, seed %llu)\n", s.name.c_str(),
              summary["scenario_hash"].get<std::string>().c_str(), static_cast<unsigned long long>(s.seed));
  std::printf("frames        %d over %.2f s at %.1f Hz\n", summary["frames"].get<int>(), s.duration,
              s.camera.frame_rate);
  std::printf("points        %zu static, %zu moving on %zu objects\n", summary["static_points"].get<std::size_t>(),
              summary["moving_points"].get<std::size_t>(), summary["moving_objects"].get<std::size_t>());
  std::printf("measurements  %ld (%ld static, %ld moving, %ld outliers); per frame %.1f mean, %d min, %d max\n",
              m["total"].get<long>(), m["static"].get<long>(), m["moving"].get<long>(), m["outliers"].get<long>(),
              m["per_frame_mean"].get<double>(), m["per_frame_min"].get<int>(), m["per_frame_max"].get<int>());
  std::printf("not measured  %ld occluded, %ld out of image, %ld out of depth, %ld dropped\n",
              nm["occluded"].get<long>(), nm["out_of_image"].get<long>(), nm["out_of_depth"].get<long>(),
              nm["dropped"].get<long>());
  if (summary.contains("imu"))
    for (const auto& u : summary["imu"])
      std::printf("imu           sensor %d: %ld samples at %g Hz\n", u["id"].get<int>(), u["samples"].get<long>(),
                  u["rate_hz"].get<double>());
  std::printf("written       %s/\n", a.out.c_str());
  return cli::kExitOk;
}

const cli::RegisterCommand kValidate(10, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* c = app.add_subcommand("validate", "Check a scenario file and report every mistake");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--set", a->overrides, "Override a value: key.path=value (repeatable)");
  return [a, c]() { return *c ? runValidate(*a) : -1; };
});

const cli::RegisterCommand kSimulate(20, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<SimulateArgs>();
  CLI::App* c = app.add_subcommand("simulate", "Simulate a scenario and write truth and measurements");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--out", a->out, "Output folder (must not exist unless --force)")
      ->required()
      ->check(cli::kFolderName);
  c->add_option("--seed", a->seed, "Seed replacing the scenario's seed")->check(cli::kSeedRange);
  c->add_option("--set", a->overrides, "Override a value: key.path=value (repeatable)");
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  c->add_flag("--allow-large", a->allow_large, "Start even when the estimated memory or output is above the thresholds");
  return [a, c]() { return *c ? runSimulate(*a) : -1; };
});

}  // namespace
