#include "sim/render_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

#include "render/gl/gl_renderer.hpp"
#include "sim/estimation_run.hpp"
#include "sim/image_sensor.hpp"
#include "sim/output_dir.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/simulate_output.hpp"
#include "sim/simulation.hpp"
#include "sim/truth/feature_ids.hpp"
#include "slam/geometry/quaternion.hpp"
#include "viz/image_files.hpp"
#include "viz/overlay.hpp"
#include "viz/video_writer.hpp"

namespace sim {

namespace {

std::string frameName(const char* prefix, int index) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s_%06d.png", prefix, index);
  return buf;
}

// viz reports a failed write as std::runtime_error; here it is an output failure.
template <class Write>
void writeOrThrow(Write&& write) {
  try {
    write();
  } catch (const std::runtime_error& e) {
    throw OutputError(e.what());
  }
}

// Depth in millimetres along the optical axis, rounded; 0 where nothing is seen; surfaces
// farther than 65.535 m saturate at 65535.
std::vector<std::uint16_t> depthMillimetres(const render::RenderedImage& img) {
  std::vector<std::uint16_t> d(static_cast<std::size_t>(img.width) * img.height);
  for (int v = 0; v < img.height; ++v)
    for (int u = 0; u < img.width; ++u) {
      const double z = img.depth_m[img.index(u, v)];
      d[img.index(u, v)] =
          std::isfinite(z) ? static_cast<std::uint16_t>(std::clamp(std::lround(z * 1000.0), 1L, 65535L)) : 0;
    }
  return d;
}

nlohmann::json surfaceTable(const Scenario& s) {
  nlohmann::json t = nlohmann::json::array();
  t.push_back({{"id", render::kGroundSurface}, {"kind", "ground"}, {"name", "ground"}});
  int i = 0;
  for (const WallConfig& w : s.world.walls) t.push_back({{"id", render::staticSurface(i++)}, {"kind", "wall"}, {"name", w.name}});
  for (const ObstacleConfig& o : s.world.obstacles)
    t.push_back({{"id", render::staticSurface(i++)}, {"kind", "obstacle"}, {"name", o.name}});
  for (std::size_t k = 0; k < s.world.objects.size(); ++k)
    t.push_back({{"id", render::objectSurface(static_cast<int>(k))},
                 {"kind", "object"},
                 {"name", s.world.objects[k].name},
                 {"object", k}});
  return t;
}

nlohmann::json cameraJson(const slam::Pinhole& c) {
  return {{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width}, {"height", c.height},
          {"pixel_centres", "integer: pixel (0, 0) covers [-0.5, 0.5) x [-0.5, 0.5), v down"}};
}

// Colour, depth and id PNGs of one frame into dir; its entry of render.json's frame list.
nlohmann::json writeFramePngs(const StagedDirectory& dir, const render::RenderedImage& img, int index, double t,
                              const slam::SE3& T_wc) {
  writeOrThrow([&] { viz::writeRgbPng(dir.file(frameName("frame", index)), img.width, img.height, img.rgb.data()); });
  const std::vector<std::uint16_t> depth = depthMillimetres(img);
  writeOrThrow([&] { viz::writeGray16Png(dir.file(frameName("depth", index)), img.width, img.height, depth.data()); });
  writeOrThrow([&] { viz::writeGray16Png(dir.file(frameName("id", index)), img.width, img.height, img.id.data()); });
  const Eigen::Vector4d q = slam::toTumOrder(slam::rotationToQuat(T_wc.R));
  return {{"index", index},
          {"t", t},
          {"colour", frameName("frame", index)},
          {"depth", frameName("depth", index)},
          {"id", frameName("id", index)},
          {"T_wc", {{"t", {T_wc.t.x(), T_wc.t.y(), T_wc.t.z()}}, {"q_xyzw", {q[0], q[1], q[2], q[3]}}}}};
}

// The estimator's view of one frame as overlay features: every measurement coloured by
// what the estimator does with it, the map's search ellipses, and map features it predicted
// but the front end did not find.
viz::OverlayFrame overlayOf(const ImageFrameView& v, double gate_sigma, const std::string& caption) {
  viz::OverlayFrame o;
  o.width = v.image->width;
  o.height = v.image->height;
  o.rgb = v.image->rgb.data();
  o.frame = v.frame;
  o.t = v.t;
  o.caption = caption;
  std::map<int, const slam::MeasurementPrediction*> pred;
  for (const slam::MeasurementPrediction& p : *v.predictions) pred[p.id] = &p;
  auto roleOf = [&](int id) {
    if (id < v.targets) return viz::FeatureRole::KnownTarget;
    switch (v.estimator->role(id)) {
      case slam::FeatureRole::KnownTarget: return viz::FeatureRole::KnownTarget;
      case slam::FeatureRole::Mapped: return viz::FeatureRole::Static;
      case slam::FeatureRole::Tracked: return viz::FeatureRole::Moving;
      case slam::FeatureRole::Classifying: return viz::FeatureRole::Undecided;
      case slam::FeatureRole::Unknown: break;
    }
    return viz::FeatureRole::Candidate;
  };

  std::set<int> measured;
  for (const slam::FeatureMeasurement& m : v.measurements->features) {
    viz::OverlayFeature of;
    of.id = FeatureIdLayout::displayId(m.id);
    of.uv = m.uv;
    of.measured = true;
    of.role = roleOf(m.id);
    of.gate_sigma = gate_sigma;
    if (const auto it = pred.find(m.id); it != pred.end()) {
      of.has_region = true;
      of.centre = it->second->uv;
      of.S = it->second->S;
    }
    measured.insert(m.id);
    o.features.push_back(of);
  }
  for (const slam::MeasurementPrediction& p : *v.predictions) {
    if (measured.count(p.id) || p.id < v.targets) continue;
    viz::OverlayFeature of;
    of.id = FeatureIdLayout::displayId(p.id);
    of.uv = p.uv;
    of.role = viz::FeatureRole::Lost;
    of.has_region = true;
    of.centre = p.uv;
    of.S = p.S;
    of.gate_sigma = gate_sigma;
    o.features.push_back(of);
  }
  return o;
}

// Video: the scenario in image mode up to frame end; frames [first, end) go into video.avi
// with overlays (and, with pngs, into PNGs as without video).
RenderOutcome writeVideoDirectory(Scenario s, const RenderOutputOptions& o, int first, int end) {
  s.sensor.type = SensorConfig::Type::Image;
  if (s.estimator.type == EstimatorConfig::Type::Bot)
    throw std::invalid_argument(
        "--video runs the scenario's estimator on rendered images; estimator type 'bot' has no SLAM to run there "
        "(use monoslam, monoslambot or oracle, e.g. --set estimator.type=monoslam)");
  RenderOutcome out;
  out.scenario_hash = scenarioHash(s);
  s.duration = (end - 1 + 0.5) / s.camera.frame_rate;  // frames 0 .. end - 1
  StagedDirectory dir(o.out, o.overwrite);
  viz::VideoWriter video(dir.file("video.avi"), s.camera.intrinsics.width, s.camera.intrinsics.height,
                         s.camera.frame_rate);
  nlohmann::json frames = nlohmann::json::array();
  RunOptions ro;
  const std::string caption = s.name + "  " + estimatorTypeName(s.estimator.type);
  ro.progress = o.progress;
  ro.on_image_frame = [&](const ImageFrameView& v) {
    if (v.frame < first) return;
    video.write(viz::drawOverlay(overlayOf(v, s.sensor.frontend.gate_sigma, caption)));
    if (o.pngs) frames.push_back(writeFramePngs(dir, *v.image, v.frame, v.t, *v.T_wc));
  };
  const RunResult r = runEstimator(s, ro);
  video.close();
  nlohmann::json j;
  j["scenario"] = s.name;
  j["scenario_hash"] = out.scenario_hash;
  j["seed"] = s.seed;
  j["version"] = versionString();
  j["estimator"] = estimatorTypeName(s.estimator.type);
  j["camera"] = cameraJson(s.camera.intrinsics);
  j["video"] = {{"file", "video.avi"},
                {"encoding", "Motion-JPEG in AVI"},
                {"frames_written", video.framesWritten()},
                {"legend", "green mapped, red tracked (moving), grey being classified / undecided, yellow "
                           "candidate, blue known target, magenta predicted but not found; ellipses: the "
                           "gate of the active search (docs/rendering.md)"}};
  j["diverged"] = r.diverged;
  if (r.diverged) j["diverged_frame"] = r.diverged_frame;
  j["frames"] = {{"first", first}, {"end", end}, {"list", frames}};
  writeFileAtomic(dir.file("render.json"), j.dump(2) + "\n");
  dir.commit();
  out.frames = video.framesWritten();
  out.diverged = r.diverged;
  return out;
}

}  // namespace

int renderedFrameEnd(const Scenario& s, int first, int end) {
  if (s.planar)
    throw std::invalid_argument("scenario '" + s.name +
                                "' is a planar robot scenario (robot:): it has no camera or world to render; use run, "
                                "mc or observe");
  const int count = s.frameCount();
  if (end < 0) end = count;
  if (first < 0 || first >= end || end > count)
    throw std::invalid_argument("frames " + std::to_string(first) + ":" + std::to_string(end) +
                                ": need 0 <= first < end <= " + std::to_string(count) + " (the scenario has " +
                                std::to_string(count) + " frames)");
  return end;
}

RenderOutcome writeRenderDirectory(const Scenario& s, const RenderOutputOptions& o) {
  const int first = o.first, end = renderedFrameEnd(s, o.first, o.end);
  if (o.video) return writeVideoDirectory(s, o, first, end);

  RenderOutcome out;
  out.scenario_hash = scenarioHash(s);
  StagedDirectory dir(o.out, o.overwrite);
  Simulation run(s, 0);
  // The renderer of image mode (textures from the seed at sensor.texels_per_m), so that the
  // PNGs are the images the front end would track.
  const render::GlRendererOptions ro = rendererOptions(s);
  render::GlRenderer renderer(s.camera.intrinsics, run.world().staticSolids(), ro);
  render::RenderedImage img;
  nlohmann::json frames = nlohmann::json::array();
  while (run.nextIndex() < end) {
    const SimFrame& f = run.step();
    if (f.index < first) continue;
    renderer.render(run.world().scene(s.camera.intrinsics, f.camera.T_wc), &img);
    frames.push_back(writeFramePngs(dir, img, f.index, f.t, f.camera.T_wc));
    if (o.progress) o.progress(f.index + 1 - first, end - first);
  }
  nlohmann::json j;
  j["scenario"] = s.name;
  j["scenario_hash"] = out.scenario_hash;
  j["seed"] = s.seed;
  j["version"] = versionString();
  j["renderer"] = renderer.glDescription();
  j["camera"] = cameraJson(s.camera.intrinsics);
  j["clip_m"] = {{"near", ro.near_m}, {"far", ro.far_m}};
  j["colour_png"] = "8-bit RGB";
  j["depth_png"] = {{"unit", "mm"},
                    {"quantity", "depth along the optical axis (camera z), rounded to 1 mm"},
                    {"zero", "no surface"},
                    {"saturates_at", 65535}};
  j["id_png"] = {{"encoding", "16-bit surface id: 0 background, 1 ground, 2 + i static solid i (walls then "
                              "obstacles), 32768 + k moving object k"},
                 {"surfaces", surfaceTable(s)}};
  j["frames"] = {{"first", first}, {"end", end}, {"list", frames}};
  writeFileAtomic(dir.file("render.json"), j.dump(2) + "\n");
  dir.commit();
  out.renderer = renderer.glDescription();
  out.frames = end - first;
  return out;
}

}  // namespace sim
