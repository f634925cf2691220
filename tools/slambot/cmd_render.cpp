// `slambot render`: the scenario's frames as images from the off-screen renderer (colour,
// depth in millimetres and surface-id PNGs with render.json), or with --video the scenario's
// estimator on the rendered images and video.avi with its features drawn on each frame. The
// folder is written by sim/render_output.hpp; this file parses and prints (docs/rendering.md).
#include <cstdio>
#include <stdexcept>


#include "cli_common.hpp"
#include "sim/render_output.hpp"
#include "sim/scenario.hpp"

namespace {

struct RenderArgs {
  std::string file, out, frames;
  std::vector<std::string> overrides;
  long long seed = -1;
  bool force = false;
  bool video = false;
  bool no_pngs = false;
};

int runRender(const RenderArgs& a) {
  sim::Scenario s;
  if (!cli::loadOrReport(a.file, a.overrides, &s)) return cli::kExitBadInput;
  if (a.seed >= 0) s.seed = static_cast<std::uint64_t>(a.seed);
  sim::RenderOutputOptions o;
  o.out = a.out;
  o.overwrite = a.force;
  o.end = s.frameCount();
  if (!a.frames.empty()) cli::parseFrameRange(a.frames, s.frameCount(), &o.first, &o.end);
  o.video = a.video;
  o.pngs = !a.no_pngs;
  cli::Progress progress("render " + s.name + (a.video ? " (image mode, video): frame" : ": frame"));
  o.progress = [&](int done, int total) { progress(done, total); };
  const sim::RenderOutcome r = sim::writeRenderDirectory(s, o);
  const slam::Pinhole& c = s.camera.intrinsics;
  if (a.video) {
    std::printf("scenario      %s (hash %s, seed %llu), estimator %s on rendered images\n", s.name.c_str(),
                r.scenario_hash.c_str(), static_cast<unsigned long long>(s.seed),
                sim::estimatorTypeName(s.estimator.type));
    std::printf("video         frames %d to %d (%d) at %d x %d%s\n", o.first, o.end - 1, r.frames, c.width, c.height,
                r.diverged ? " (the filter diverged: later frames show no estimate)" : "");
  } else {
    std::printf("scenario      %s (hash %s, seed %llu)\n", s.name.c_str(), r.scenario_hash.c_str(),
                static_cast<unsigned long long>(s.seed));
    std::printf("rendered      frames %d to %d (%d) at %d x %d with %s\n", o.first, o.end - 1, r.frames, c.width,
                c.height, r.renderer.c_str());
  }
  std::printf("written       %s/\n", a.out.c_str());
  return cli::kExitOk;
}

const cli::RegisterCommand kRender(25, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* c = app.add_subcommand("render", "Render a scenario's frames: colour, depth and surface-id PNGs");
  c->add_option("scenario", a->file, "Scenario YAML file")->required();
  c->add_option("--out", a->out, "Output folder (must not exist unless --force)")
      ->required()
      ->check(cli::kFolderName);
  c->add_option("--frames", a->frames, "Frames A:B to render, A included, B not (default: all)");
  c->add_option("--seed", a->seed, "Seed replacing the scenario's seed")->check(cli::kSeedRange);
  c->add_option("--set", a->overrides, "Override a value: key.path=value (repeatable)");
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  c->add_flag("--video", a->video,
              "Run the scenario's estimator on the rendered images and write video.avi with the features, their "
              "search ellipses and roles drawn on each frame");
  // A plain flag: CLI11 prints a negated one's default as "--no-png{false}".
  c->add_flag("--no-png", a->no_pngs, "With --video: write the video only, no PNG frames");
  return [a, c]() { return *c ? runRender(*a) : -1; };
});

}  // namespace
