// `slambot segment`: moving objects of a static-camera video (slam/detection): the GMM background
// model, its MAP-MRF labelling (graph cut, ICM, or none), OpenCV's MOG2 as a baseline, objects,
// Kalman tracks, and with --gt their scores against MOTChallenge ground truth
// (docs/detection.md). The folder appears complete or not at all.
#include <chrono>
#include <cmath>
#include <memory>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <stdexcept>

#include "cli_common.hpp"
#include "sim/output_dir.hpp"
#include "sim/simulate_output.hpp"
#include "slam/detection/mot_metrics.hpp"
#include "slam/detection/segmentation_pipeline.hpp"
#include "viz/image_files.hpp"
#include "viz/video_reader.hpp"
#include "viz/video_writer.hpp"

namespace {

namespace det = slam::detection;

struct SegmentArgs {
  std::string video, out, gt, labelling = "graphcut";
  double beta = 2.0;
  double max_background_cost = 16.0;
  int min_area = 150;
  int max_frames = 0;
  bool grey = false;
  bool force = false;
  bool no_masks = false;
  bool overlay_video = false;
};

// A frame with the foreground tinted red, the objects' boxes in white and the confirmed tracks'
// boxes in a colour of their id, with the id; RGB for viz::VideoWriter.
std::vector<std::uint8_t> overlayFrame(const cv::Mat& bgr, const det::FrameResult& r) {
  cv::Mat img;
  if (bgr.channels() == 1)
    cv::cvtColor(bgr, img, cv::COLOR_GRAY2BGR);
  else
    img = bgr.clone();
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x)
      if (r.mask.labels[static_cast<std::size_t>(y) * img.cols + x]) {
        cv::Vec3b& p = img.at<cv::Vec3b>(y, x);
        p = cv::Vec3b(p[0] / 2, p[1] / 2, static_cast<std::uint8_t>(p[2] / 2 + 127));
      }
  auto rect = [](const det::Box& b) {
    return cv::Rect(static_cast<int>(std::lround(b.x)), static_cast<int>(std::lround(b.y)),
                    static_cast<int>(std::lround(b.w)), static_cast<int>(std::lround(b.h)));
  };
  for (const det::DetectedObject& o : r.objects) cv::rectangle(img, rect(o.box), cv::Scalar(255, 255, 255), 1);
  for (const det::Track& t : r.tracks) {
    const cv::Scalar colour(60 + (t.id * 97) % 196, 60 + (t.id * 57) % 196, 60 + (t.id * 151) % 196);
    const cv::Rect b = rect(t.box());
    cv::rectangle(img, b, colour, 2);
    cv::putText(img, std::to_string(t.id), cv::Point(b.x, std::max(12, b.y - 3)), cv::FONT_HERSHEY_SIMPLEX, 0.5, colour, 2);
  }
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  return std::vector<std::uint8_t>(rgb.data, rgb.data + rgb.total() * 3);
}

nlohmann::json scoresJson(const det::MotScores& s) {
  return {{"frames", s.frames},
          {"truths", s.truths},
          {"hypotheses", s.hypotheses},
          {"ignored_hypotheses", s.ignored_hypotheses},
          {"detection", {{"tp", s.det_tp}, {"precision", s.det_precision}, {"recall", s.det_recall}}},
          {"clear_mot",
           {{"mota", s.mota},
            {"motp_iou", s.motp},
            {"matches", s.matches},
            {"false_positives", s.false_positives},
            {"misses", s.misses},
            {"id_switches", s.id_switches}}},
          {"identity",
           {{"idf1", s.idf1},
            {"idp", s.idp},
            {"idr", s.idr},
            {"idtp", s.idtp},
            {"idfp", s.idfp},
            {"idfn", s.idfn},
            {"truth_ids", s.truth_ids},
            {"hypothesis_ids", s.hypothesis_ids}}}};
}

int runSegment(const SegmentArgs& a) {
  const bool mog2 = a.labelling == "mog2";
  det::PipelineOptions po;
  if (!mog2 && !det::parseLabelling(a.labelling, &po.labelling))
    throw std::invalid_argument("--labelling '" + a.labelling + "': expected graphcut, icm, gmm or mog2");
  po.mrf.smoothness = a.beta;
  po.mrf.max_background_cost = a.max_background_cost;
  po.objects.min_area_px = a.min_area;
  sim::checkOutputTarget(a.out, a.force);

  std::vector<det::MotRow> truth;
  if (!a.gt.empty()) truth = det::readMotFile(a.gt);  // throws "file:line: ..." (exit 2)

  viz::VideoReader cap(a.video);  // OpenCV with FFmpeg, in the media plugin
  const int declared = cap.declaredFrames();
  double fps = cap.fps();
  if (!(fps > 0.0)) fps = 10.0;
  po.tracker.frame_dt = 1.0 / fps;

  sim::StagedDirectory staged(a.out, a.force);
  if (!a.no_masks) std::filesystem::create_directory(staged.file("masks"));
  sim::TextFile detections(staged.file("detections.txt")), tracks(staged.file("tracks.txt"));
  det::SegmentationPipeline pipeline(po);
  cv::Ptr<cv::BackgroundSubtractorMOG2> baseline = cv::createBackgroundSubtractorMOG2();
  std::vector<det::MotRow> det_rows, track_rows;
  std::unique_ptr<viz::VideoWriter> overlay;
  std::vector<std::uint8_t> frame_bytes;
  cv::Mat frame, input, fg;
  int frames = 0, width = 0, height = 0;
  double seconds = 0.0;
  cli::Progress progress("segment " + a.video + ": frame");
  const int limit = a.max_frames > 0 ? (declared > 0 ? std::min(a.max_frames, declared) : a.max_frames) : declared;
  while (a.max_frames <= 0 || frames < a.max_frames) {
    int frame_w = 0, frame_h = 0;
    if (!cap.read(&frame_bytes, &frame_w, &frame_h)) {
      if (frames == 0) throw std::invalid_argument(a.video + ": opened, but no frame could be decoded");
      if (declared > 0 && frames < limit)
        throw std::invalid_argument(a.video + ": frame " + std::to_string(frames + 1) + " of " + std::to_string(declared) +
                                    " could not be decoded; nothing written");
      break;
    }
    frame = cv::Mat(frame_h, frame_w, CV_8UC3, frame_bytes.data());  // B G R, valid until the next read
    if (frames == 0) width = frame.cols, height = frame.rows;
    if (frame.cols != width || frame.rows != height)
      throw std::invalid_argument(a.video + ": frame " + std::to_string(frames + 1) + " is " + std::to_string(frame.cols) +
                                  "x" + std::to_string(frame.rows) + ", the first was " + std::to_string(width) + "x" +
                                  std::to_string(height));
    if (a.grey)
      cv::cvtColor(frame, input, cv::COLOR_BGR2GRAY);
    else
      input = frame;
    ++frames;
    const auto t0 = std::chrono::steady_clock::now();
    det::FrameResult r;
    if (mog2) {
      baseline->apply(input, fg);
      det::LabelImage m(fg.cols, fg.rows);
      for (int y = 0; y < fg.rows; ++y)
        for (int x = 0; x < fg.cols; ++x) m.labels[static_cast<std::size_t>(y) * fg.cols + x] = fg.at<std::uint8_t>(y, x) == 255;
      r = pipeline.processMask(std::move(m));  // MOG2's shadows (127) count as background
    } else {
      det::ImageU8 img(input.cols, input.rows, input.channels());
      const std::size_t row = static_cast<std::size_t>(input.cols) * input.channels();
      for (int y = 0; y < input.rows; ++y) std::memcpy(&img.data[y * row], input.ptr(y), row);
      r = pipeline.process(img);
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const det::DetectedObject& o : r.objects) {
      det_rows.push_back(det::MotRow{frames, -1, o.box, 1.0});
      detections.line(det::formatMotRow(det_rows.back()));
    }
    for (const det::Track& t : r.tracks) {
      track_rows.push_back(det::MotRow{frames, t.id, t.box(), 1.0});
      tracks.line(det::formatMotRow(track_rows.back()));
    }
    if (a.overlay_video) {
      if (!overlay) overlay = std::make_unique<viz::VideoWriter>(staged.file("overlay.avi"), width, height, fps);
      overlay->write(overlayFrame(input, r));
    }
    if (!a.no_masks) {
      cv::Mat png(r.mask.height, r.mask.width, CV_8U);
      for (int y = 0; y < png.rows; ++y)
        for (int x = 0; x < png.cols; ++x) png.at<std::uint8_t>(y, x) = r.mask.labels[static_cast<std::size_t>(y) * png.cols + x] ? 255 : 0;
      char name[32];
      std::snprintf(name, sizeof name, "masks/%06d.png", frames);
      try {
        viz::writeGray8Png(staged.file(name), png.cols, png.rows, png.ptr<std::uint8_t>(0));
      } catch (const std::runtime_error& e) {
        throw sim::OutputError(staged.file(name) + ": PNG write failed (" + e.what() + ")");
      }
    }
    progress(frames, limit > 0 ? limit : frames);
  }
  detections.close();
  tracks.close();
  if (overlay) overlay->close();

  nlohmann::json j;
  j["video"] = a.video;
  j["version"] = sim::versionString();
  j["frames"] = frames;
  j["size"] = {width, height};
  j["input"] = a.grey ? "grey" : "colour";
  j["labelling"] = a.labelling;
  j["mrf"] = {{"beta", a.beta}, {"max_background_cost", a.max_background_cost}};
  j["min_area_px"] = a.min_area;
  j["tracker"] = {{"frame_dt", po.tracker.frame_dt},       {"accel_sd", po.tracker.accel_sd},
                  {"measurement_sd", po.tracker.measurement_sd}, {"gate_chi2", po.tracker.gate_chi2},
                  {"min_hits", po.tracker.min_hits},       {"max_misses", po.tracker.max_misses}};
  j["detections"] = det_rows.size();
  j["track_boxes"] = track_rows.size();
  det::MotScores ds, ts;
  if (!a.gt.empty()) {
    std::vector<det::MotRow> gt;  // the frames processed only
    for (const det::MotRow& r : truth)
      if (r.frame <= frames) gt.push_back(r);
    ds = det::scoreMot(gt, det_rows);
    ts = det::scoreMot(gt, track_rows);
    j["ground_truth"] = a.gt;
    j["scores"] = {{"detections", scoresJson(ds)}, {"tracks", scoresJson(ts)}};
  }
  sim::writeFileAtomic(staged.file("scores.json"), j.dump(2) + "\n");
  staged.commit();

  std::printf("video         %s: %d frames at %d x %d (%s), labelling %s", a.video.c_str(), frames, width, height,
              a.grey ? "grey" : "colour", a.labelling.c_str());
  if (a.labelling == "graphcut" || a.labelling == "icm") std::printf(" (beta %g)", a.beta);
  std::printf("\nspeed         %.1f frames/s (segmentation and tracking, decoding and writing excluded)\n",
              frames / std::max(seconds, 1e-9));
  std::printf("objects       %zu detections, %zu track boxes\n", det_rows.size(), track_rows.size());
  if (!a.gt.empty()) {
    std::printf("detections    precision %.4f recall %.4f (IoU >= 0.5)\n", ds.det_precision, ds.det_recall);
    std::printf("tracks        precision %.4f recall %.4f  MOTA %.4f  MOTP %.4f  IDF1 %.4f  switches %ld\n",
                ts.det_precision, ts.det_recall, ts.mota, ts.motp, ts.idf1, ts.id_switches);
  }
  std::printf("written       %s/\n", a.out.c_str());
  return cli::kExitOk;
}

const cli::RegisterCommand kSegment(38, [](CLI::App& app) -> std::function<int()> {
  auto a = std::make_shared<SegmentArgs>();
  CLI::App* c = app.add_subcommand("segment", "Moving-object masks, boxes and tracks of a static-camera video, scored with --gt");
  c->add_option("video", a->video, "Video file (any OpenCV/FFmpeg can decode)")->required();
  c->add_option("--out", a->out, "Output folder (must not exist unless --force)")->required()->check(cli::kFolderName);
  c->add_option("--gt", a->gt, "MOTChallenge ground truth (frame,id,x,y,w,h,conf,...; conf 0 is ignored)");
  c->add_option("--labelling", a->labelling, "graphcut (GMM + MRF, exact), icm (GMM + MRF, local), gmm (none), mog2 (OpenCV baseline)")
      ->check(CLI::IsMember({"graphcut", "icm", "gmm", "mog2"}))
      ->capture_default_str();
  c->add_option("--beta", a->beta, "MRF smoothness: cost of a pair of neighbours with different labels")
      ->check(cli::kNonNegativeReal)
      ->capture_default_str();
  c->add_option("--max-bg-cost", a->max_background_cost, "MRF: cap of a pixel's background cost (>= 8 keeps the GMM's decisions)")
      ->check(cli::kPositiveReal)
      ->capture_default_str();
  c->add_option("--min-area", a->min_area, "Smallest object kept [pixels]")->check(cli::kCount)->capture_default_str();
  c->add_option("--frames", a->max_frames, "Process at most this many frames (0: all)")->check(cli::kCount);
  c->add_flag("--grey", a->grey, "Model grey levels instead of colour");
  c->add_flag("--force", a->force, "Replace an existing output folder once the new one is complete");
  c->add_flag("--no-masks", a->no_masks, "Do not write the mask PNGs");
  c->add_flag("--video", a->overlay_video,
              "Also write overlay.avi (Motion-JPEG): the foreground tinted red, objects' boxes white, tracks' boxes "
              "with their ids");
  return [a, c]() { return *c ? runSegment(*a) : -1; };
});

}  // namespace
