#pragma once
// The global map of a local-map filter (estimator.local_maps) at the end of a run: scored
// against the truth (NEES of base frames and features), written as three files of the run
// folder and summarised in summary.json "local_maps" (docs/output-formats.md, docs/localmaps.md).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/output_dir.hpp"
#include "sim/truth/truth_source.hpp"

namespace sim {

/// The estimator's global map and local maps scored: a base frame against the true camera pose
/// of the frame it was created at (`frame_truth[frame]`), a feature against its true position.
LocalMapsResult scoreLocalMaps(const slam::LocalMapsEstimator& est, const TruthSource& truth,
                               const std::vector<FrameMetrics>& frames, const std::vector<slam::SE3>& frame_truth);

/// global_base_frames.csv, global_features.csv and local_maps.csv into `out`.
void writeLocalMapsFiles(const LocalMapsResult& lm, StagedDirectory& out);

/// summary.json "local_maps": counts, mean NEES and the fraction within the two-sided 95%
/// chi-square interval of one value (base frames 6 dof, features 3 dof, known-target points left out).
nlohmann::json localMapsSummary(const LocalMapsResult& lm);

}  // namespace sim
