// Detection and CLEAR-MOT / identity scores on hand-made cases whose answers are counted by
// hand in the comments, and the MOTChallenge reader's errors.
#include <catch2/catch.hpp>

#include "slam/detection/mot_metrics.hpp"

using namespace slam::detection;

namespace {
const Box A{0, 0, 10, 10}, B{50, 0, 10, 10}, C{100, 100, 20, 20}, far{300, 300, 10, 10};
const Box A_shift{2.5, 0, 10, 10};  // IoU with A: 75 / 125 = 0.6
const Box A_small{3, 3, 4, 10};     // inside A (rows 3..13 overlap 7): IoU 28 / 112 = 0.25
MotRow row(int f, int id, const Box& b, double conf = 1.0) { return MotRow{f, id, b, conf}; }
}  // namespace

TEST_CASE("MOT scores: perfect tracks", "[unit][detection]") {
  std::vector<MotRow> gt, hyp;
  for (int f = 1; f <= 5; ++f) {
    gt.push_back(row(f, 1, A)), gt.push_back(row(f, 2, B));
    hyp.push_back(row(f, 7, A)), hyp.push_back(row(f, 8, B));
  }
  const MotScores s = scoreMot(gt, hyp);
  CHECK(s.truths == 10);
  CHECK(s.mota == 1.0);
  CHECK(s.motp == 1.0);
  CHECK(s.idf1 == 1.0);
  CHECK(s.det_precision == 1.0);
  CHECK(s.det_recall == 1.0);
  CHECK(s.id_switches == 0);
}

TEST_CASE("MOT scores: a miss, a false positive, two switches and an ignored box", "[unit][detection]") {
  // f1: g1=A g2=B, h10=A h20=B                  2 matches
  // f2: g1=A g2=B, h10=A h30=far               1 match, g2 missed, h30 false positive
  // f3: g1=A g2=B, h20=A h10=B                 2 matches, both identities switch
  // f4: g1=A, ignored C; h20=A_shift h40=C    h40 dropped (on the ignored box); g1-h20 IoU 0.6
  // f5: g1=A, h50=A_small                      IoU 0.25 < 0.5: a miss and a false positive
  std::vector<MotRow> gt{row(1, 1, A), row(1, 2, B), row(2, 1, A), row(2, 2, B), row(3, 1, A),
                         row(3, 2, B), row(4, 1, A), row(4, 3, C, 0.0), row(5, 1, A)};
  std::vector<MotRow> hyp{row(1, 10, A), row(1, 20, B),       row(2, 10, A),      row(2, 30, far), row(3, 20, A),
                          row(3, 10, B), row(4, 20, A_shift), row(4, 40, C, 0.9), row(5, 50, A_small)};
  const MotScores s = scoreMot(gt, hyp);
  CHECK(s.frames == 5);
  CHECK(s.truths == 8);
  CHECK(s.hypotheses == 8);
  CHECK(s.ignored_hypotheses == 1);
  CHECK(s.matches == 6);
  CHECK(s.misses == 2);
  CHECK(s.false_positives == 2);
  CHECK(s.id_switches == 2);
  CHECK(s.mota == Approx(1.0 - 6.0 / 8.0));
  CHECK(s.motp == Approx(5.6 / 6.0));
  CHECK(s.det_tp == 6);
  CHECK(s.det_precision == Approx(6.0 / 8.0));
  CHECK(s.det_recall == Approx(6.0 / 8.0));
  // Identity overlaps: (1,10) 2 frames, (1,20) 2, (2,20) 1, (2,10) 1: the best one-to-one
  // pairing has 3 frames.
  CHECK(s.idtp == 3);
  CHECK(s.idf1 == Approx(6.0 / 16.0));
  CHECK(s.idp == Approx(3.0 / 8.0));
  CHECK(s.idr == Approx(3.0 / 8.0));
  CHECK(s.truth_ids == 2);
  CHECK(s.hypothesis_ids == 4);  // 10, 20, 30, 50 (40 left with the ignored box)

  // Without the devkit's ignore step the hypothesis on the ignored box is a false positive.
  MotOptions o;
  o.drop_hypotheses_on_ignored = false;
  const MotScores t = scoreMot(gt, hyp, o);
  CHECK(t.false_positives == 3);
  CHECK(t.hypotheses == 9);
  CHECK(t.mota == Approx(1.0 - 7.0 / 8.0));
}

TEST_CASE("MOT scores: a kept correspondence wins over a closer newcomer", "[unit][detection]") {
  // g1 followed by h1; at f2 h2 sits exactly on g1 but h1 still overlaps it at 0.6: h1 is kept
  // (CLEAR-MOT's continuity), no switch, h2 is a false positive.
  std::vector<MotRow> gt{row(1, 1, A), row(2, 1, A)};
  std::vector<MotRow> hyp{row(1, 1, A), row(2, 1, A_shift), row(2, 2, A)};
  const MotScores s = scoreMot(gt, hyp);
  CHECK(s.matches == 2);
  CHECK(s.id_switches == 0);
  CHECK(s.false_positives == 1);
  CHECK(s.motp == Approx(0.8));
  CHECK(s.det_tp == 2);  // the detection score picks the better box per frame, any identity
}

TEST_CASE("MOTChallenge reader: rows, and errors naming the line", "[unit][detection]") {
  const auto rows = parseMot("1,9,499,158,31.03,75.17,1,-4.1,-7.3,0\n\n2,-1,1.5,2,3,4,0.25\n", "gt.txt");
  REQUIRE(rows.size() == 2);
  CHECK(rows[0].frame == 1);
  CHECK(rows[0].id == 9);
  CHECK(rows[0].box.w == Approx(31.03));
  CHECK(rows[1].conf == 0.25);
  CHECK(formatMotRow(rows[1]) == "2,-1,1.50,2.00,3.00,4.00,0.25,-1,-1,-1");
  auto message = [](const std::string& text) {
    try {
      parseMot(text, "gt.txt");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(message("1,1,0,0,1,1,1\n1,2,0,zero,1,1,1\n") == "gt.txt:2: field 4 (y): expected a number, found 'zero'");
  CHECK(message("1,1,0,0,1,1\n") ==
        "gt.txt:1: expected at least 7 comma-separated fields (frame,id,x,y,w,h,conf,...), found 6");
  CHECK(message("1.5,1,0,0,1,1,1\n") == "gt.txt:1: field 1 (frame): expected a whole number, found '1.5'");
  CHECK(message("0,1,0,0,1,1,1\n") == "gt.txt:1: field 1 (frame): expected a frame number >= 1, found 0");
  CHECK(message("1,1,0,0,-1,1,1\n") == "gt.txt:1: fields 5-6 (width, height): expected >= 0, found -1, 1");
  CHECK_THROWS_WITH(readMotFile("/nonexistent/gt.txt"), "/nonexistent/gt.txt: cannot open the file for reading");
}
