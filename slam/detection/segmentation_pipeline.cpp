#include "slam/detection/segmentation_pipeline.hpp"

#include <utility>

namespace slam::detection {

const char* labellingName(Labelling l) {
  switch (l) {
    case Labelling::kGmm: return "gmm";
    case Labelling::kIcm: return "icm";
    case Labelling::kGraphCut: return "graphcut";
  }
  return "?";
}

bool parseLabelling(const std::string& name, Labelling* out) {
  for (Labelling l : {Labelling::kGmm, Labelling::kIcm, Labelling::kGraphCut})
    if (name == labellingName(l)) {
      *out = l;
      return true;
    }
  return false;
}

SegmentationPipeline::SegmentationPipeline(const PipelineOptions& options)
    : options_(options), gmm_(options.gmm), tracker_(options.tracker) {}

FrameResult SegmentationPipeline::process(const ImageU8& image) {
  FrameResult r;
  if (options_.labelling == Labelling::kGmm) {
    r.mask = gmm_.apply(image);
  } else {
    gmm_.apply(image, &costs_);
    dataTerm(costs_, options_.mrf, &data_);
    r.mask = options_.labelling == Labelling::kIcm ? labelIcm(data_, options_.mrf) : cut_.solve(data_, options_.mrf);
  }
  return processMask(std::move(r.mask));
}

FrameResult SegmentationPipeline::processMask(LabelImage mask) {
  FrameResult r;
  r.mask = std::move(mask);
  r.objects = connectedObjects(r.mask, options_.objects);
  std::vector<Box> boxes;
  for (const DetectedObject& o : r.objects) boxes.push_back(o.box);
  r.object_track = tracker_.step(boxes);
  r.tracks = tracker_.reported();
  return r;
}

}  // namespace slam::detection
