#pragma once
// `slambot export`: a scenario's rendered images, IMU and ground truth in the folder layout,
// calibration files and frame conventions of a public dataset (EuRoC MAV, TUM RGB-D, KITTI
// odometry), so that other SLAM systems run on a slambot scene with their stock loaders and
// their output can be scored against slambot's truth with `slambot eval`. Each export also
// holds slambot's own truth in slambot's world frame (slambot/truth_cam.tum, truth_objects.csv)
// and export.json naming every frame transform used. Written through a staging folder:
// complete or not at all. Formats and frames: docs/export.md.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sim/scenario.hpp"

namespace sim {

enum class DatasetFormat { Euroc, TumRgbd, Kitti };

/// "euroc", "tum-rgbd", "kitti".
const char* datasetFormatName(DatasetFormat f);
/// Parses a format name; false for anything else.
bool parseDatasetFormat(const std::string& name, DatasetFormat* out);

struct ExportOptions {
  std::string out;          ///< output folder; must not exist unless overwrite
  bool overwrite = false;   ///< replace an existing output folder of slambot's
  DatasetFormat format = DatasetFormat::Euroc;
  std::uint64_t run = 0;    ///< Monte Carlo run index: the random streams (noise, jitter, objects)
  int first = 0;            ///< first frame exported
  int end = -1;             ///< one past the last frame exported; -1: all
  std::string sequence = "00";  ///< KITTI: the sequence folder name (two digits)
  /// Called after each frame: (frames done, frames in all); may be empty.
  std::function<void(int, int)> progress;
};

struct ExportOutcome {
  std::string scenario_hash;
  int frames = 0;              ///< frames exported
  bool stereo = false;         ///< a right camera was exported
  std::int64_t imu_samples = 0;  ///< IMU rows written (EuRoC)
  std::int64_t depth_clipped = 0;  ///< TUM: depth pixels beyond 65535 / 5000 m, written as 0 (no data)
  /// What the format could not express, e.g. "KITTI odometry has no IMU: the scenario's IMU is
  /// not exported"; also in export.json.
  std::vector<std::string> notes;
};

/// Export the scenario's frames [first, end) of run `run`. Throws std::invalid_argument for a
/// frame range outside the scenario, a planar robot scenario or a bad sequence name, OutputError / OutputRefused for
/// the folder, std::runtime_error when OSMesa fails. Nothing is left at options.out then.
ExportOutcome exportDataset(const Scenario& scenario, const ExportOptions& options);

}  // namespace sim
