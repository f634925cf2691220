#pragma once
// The image path of moving-object detection on a static camera, frame by frame: the GMM
// background model, the MAP-MRF labelling of its costs (none, ICM or graph cut), the objects of
// the mask and their Kalman tracks. Camera-motion compensation is not in it yet (docs/detection.md).

#include <string>
#include <vector>

#include "slam/detection/background_gmm.hpp"
#include "slam/detection/connected_objects.hpp"
#include "slam/detection/image_u8.hpp"
#include "slam/detection/mrf_labelling.hpp"
#include "slam/detection/object_tracker.hpp"

namespace slam::detection {

enum class Labelling { kGmm, kIcm, kGraphCut };

/// "gmm", "icm", "graphcut".
const char* labellingName(Labelling l);
/// The inverse of labellingName; false for another name.
bool parseLabelling(const std::string& name, Labelling* out);

struct PipelineOptions {
  GmmOptions gmm;
  Labelling labelling = Labelling::kGraphCut;
  MrfOptions mrf;
  ObjectOptions objects;
  TrackerOptions tracker;
};

struct FrameResult {
  LabelImage mask;                       ///< the labelling (1 = foreground)
  std::vector<DetectedObject> objects;   ///< objects of the mask
  std::vector<int> object_track;         ///< per object, its track id
  std::vector<Track> tracks;             ///< confirmed tracks updated this frame
};

class SegmentationPipeline {
 public:
  explicit SegmentationPipeline(const PipelineOptions& options = {});
  FrameResult process(const ImageU8& image);
  /// The objects and tracks of a mask computed elsewhere (e.g. by a baseline subtractor).
  FrameResult processMask(LabelImage mask);
  const PipelineOptions& options() const { return options_; }

 private:
  PipelineOptions options_;
  BackgroundGmm gmm_;
  GraphCutLabeller cut_;
  ObjectTracker tracker_;
  BackgroundCosts costs_;  // kept between frames: their storage is reused
  DataTerm data_;
};

}  // namespace slam::detection
