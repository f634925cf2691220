#pragma once
// Scores of object detections and tracks against MOTChallenge ground truth: box-level precision
// and recall at an IoU threshold, CLEAR-MOT (Bernardin and Stiefelhagen, EURASIP JIVP 2008:
// MOTA, MOTP, identity switches) and the identity scores IDF1/IDP/IDR (Ristani et al., ECCV
// 2016 workshops), with the MOTChallenge protocol: boxes of confidence 0 in the ground truth are
// ignored (a hypothesis matched to one is neither a true nor a false positive), every matching
// is one-to-one and optimal (slam/detection/assignment.hpp). Also the reader and writer of
// the MOTChallenge text format, `frame,id,x,y,w,h,conf,X,Y,Z`.

#include <map>
#include <string>
#include <vector>

#include "slam/detection/box.hpp"

namespace slam::detection {

struct MotRow {
  int frame = 0;      ///< 1-based
  int id = -1;        ///< object or track id (-1: a detection without identity)
  Box box;
  double conf = 1.0;  ///< ground truth: 0 = ignore, 1 = consider; hypotheses: a score
};

/// Rows of a MOTChallenge file (at least 7 comma-separated numbers a line, empty lines skipped).
/// Throws std::invalid_argument "path:line: ..." naming what was expected for a missing file,
/// a line that does not parse, a frame < 1, or a negative width or height.
std::vector<MotRow> readMotFile(const std::string& path);
/// The same from text; `name` is used in the messages.
std::vector<MotRow> parseMot(const std::string& text, const std::string& name);
/// One line in the format: frame,id,x,y,w,h,conf,-1,-1,-1 (boxes to 2 decimals).
std::string formatMotRow(const MotRow& r);

struct MotOptions {
  double iou_threshold = 0.5;  ///< a hypothesis and a truth match when their IoU is at least this
  /// true: drop hypotheses matched to an ignored (conf 0) truth box before scoring, as the
  /// MOTChallenge devkit does; false: only drop the ignored truth (py-motmetrics' MOT15 loader),
  /// so a hypothesis on one counts as a false positive.
  bool drop_hypotheses_on_ignored = true;
};

struct MotScores {
  int frames = 0;           ///< frames with truth or hypotheses
  long truths = 0;          ///< truth boxes scored (not ignored)
  long hypotheses = 0;      ///< hypothesis boxes scored (after the ignore step)
  long ignored_hypotheses = 0;
  // Detection (each frame on its own; identities play no part).
  long det_tp = 0;
  double det_precision = 0.0, det_recall = 0.0;
  // CLEAR-MOT.
  long matches = 0, false_positives = 0, misses = 0, id_switches = 0;
  double mota = 0.0;        ///< 1 - (misses + false positives + switches) / truths
  double motp = 0.0;        ///< mean IoU of the matched pairs (MOTChallenge's MOTP, as a fraction)
  // Identity scores: the one-to-one truth-id to hypothesis-id assignment of most matched frames.
  long idtp = 0, idfp = 0, idfn = 0;
  double idf1 = 0.0, idp = 0.0, idr = 0.0;
  int truth_ids = 0, hypothesis_ids = 0;
};

/// Score hypotheses (e.g. tracks, ids >= 0) against the truth. For detections without identity
/// only the detection scores mean anything.
MotScores scoreMot(const std::vector<MotRow>& truth, const std::vector<MotRow>& hypotheses, const MotOptions& options = {});

}  // namespace slam::detection
