#pragma once
// The folders of `slambot render`: a scenario's frames from the off-screen renderer as colour
// (8-bit RGB PNG), depth (16-bit PNG in millimetres) and surface-id (16-bit PNG) images with
// render.json describing the camera, the encodings and each frame's camera pose; or, with
// `video`, the scenario's estimator run on the rendered images (image mode) and video.avi
// showing each frame with the estimator's features, their search ellipses and roles.
// Written through a staging folder: complete or not at all. Formats: docs/rendering.md.

#include <functional>
#include <string>

#include "sim/scenario.hpp"

namespace sim {

struct RenderOutputOptions {
  std::string out;         ///< output folder; must not exist unless overwrite
  bool overwrite = false;  ///< replace an existing output folder of slambot's (sim/output_dir.hpp)
  int first = 0;           ///< first frame written, 0 <= first < end
  int end = -1;            ///< one past the last frame written, <= the scenario's frames; -1: all
  bool video = false;      ///< run the estimator on the rendered images and write video.avi
  bool pngs = true;        ///< with video: also the PNGs of frames first .. end-1 (always without video)
  /// Called after each frame: (frames done, frames in all); may be empty. Without video it
  /// counts the frames written, with video every frame the estimator runs (from frame 0).
  std::function<void(int, int)> progress;
};

struct RenderOutcome {
  std::string scenario_hash;  ///< sim::scenarioHash of the scenario
  std::string renderer;       ///< the OpenGL renderer's description (without video)
  int frames = 0;             ///< frames written: PNG sets, or with video the frames of video.avi
  bool diverged = false;      ///< with video: the filter diverged (later frames show no estimate)
};

/// The end of the frame range [first, end) of `s` to render (end -1: all its frames), checked
/// for `render` and `export`: throws std::invalid_argument for a range outside the scenario
/// (0 <= first < end <= frames) or a planar robot scenario, which has no camera or world.
int renderedFrameEnd(const Scenario& s, int first, int end);

/// Render the scenario's frames [first, end) into options.out. Throws std::invalid_argument
/// for a frame range outside the scenario or, with video, an estimator type that has no SLAM
/// to run on images (`bot`); OutputError when writing fails; std::runtime_error when OSMesa
/// or GL fail. Nothing is left at options.out on any of these.
RenderOutcome writeRenderDirectory(const Scenario& scenario, const RenderOutputOptions& options);

}  // namespace sim
