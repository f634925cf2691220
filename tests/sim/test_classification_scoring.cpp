// Tests of sim/scoring/classification: the exact binomial interval against published values,
// the three views of the records, the figures (confusion, precision, recall, F1, false-alarm
// rate, delays) on a hand-made set, and the CSV round trip.
#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>

#include "sim/scoring/classification.hpp"

using namespace sim;
using slam::MotionClass;

namespace {
ClassifiedFeature record(int id, int attempt, bool truth_moving, MotionClass d, int first, int decided) {
  ClassifiedFeature f;
  f.rec.id = id;
  f.rec.attempt = attempt;
  f.rec.first_frame = first;
  f.rec.decision_frame = decided;
  f.rec.decision = d;
  f.rec.given_up = d == MotionClass::Undecided && decided >= 0;
  f.rec.T = 1.5;
  f.rec.dof = 3;
  f.rec.threshold = 11.34;
  f.truth_moving = truth_moving;
  f.truth_speed = truth_moving ? 0.7 : 0.0;
  f.object = truth_moving ? 2 : -1;
  return f;
}
}  // namespace

TEST_CASE("Clopper-Pearson interval matches published values", "[classification][unit]") {
  // Exact 95% intervals (e.g. Brown, Cai, DasGupta 2001; any table): 0/10 -> [0, 0.3085],
  // 5/10 -> [0.1871, 0.8129], 1/20 -> [0.00127, 0.2487].
  auto a = binomialInterval(0, 10);
  CHECK(a.first == 0.0);
  CHECK(a.second == Approx(0.30850).margin(5e-5));
  auto b = binomialInterval(5, 10);
  CHECK(b.first == Approx(0.18709).margin(5e-5));
  CHECK(b.second == Approx(0.81291).margin(5e-5));
  auto c = binomialInterval(1, 20);
  CHECK(c.first == Approx(0.00127).margin(5e-5));
  CHECK(c.second == Approx(0.24873).margin(5e-5));
  auto d = binomialInterval(10, 10);
  CHECK(d.second == 1.0);
  auto e = binomialInterval(0, 0);
  CHECK(e.first == 0.0);
  CHECK(e.second == 1.0);
}

TEST_CASE("classification figures from a hand-made set of records", "[classification][unit]") {
  std::vector<ClassifiedFeature> r = {
      record(1, 0, false, MotionClass::Static, 0, 10),   // TN
      record(2, 0, false, MotionClass::Static, 0, 20),   // TN
      record(3, 0, false, MotionClass::Moving, 5, 15),   // FP
      record(4, 0, false, MotionClass::Undecided, 0, 90),
      record(5, 0, true, MotionClass::Moving, 0, 4),     // TP
      record(6, 0, true, MotionClass::Moving, 0, 6),     // TP
      record(7, 0, true, MotionClass::Static, 0, 8),     // FN at first ...
      record(7, 1, true, MotionClass::Moving, 30, 40),   // ... TP after the re-test
  };
  const ClassificationCounts first = countClassifications(r, ClassificationView::First);
  CHECK(first.n[0][0] == 2);
  CHECK(first.n[0][1] == 1);
  CHECK(first.n[0][2] == 1);
  CHECK(first.n[1][1] == 2);
  CHECK(first.n[1][0] == 1);
  CHECK(first.delays.size() == 6);
  const nlohmann::json j = classificationJson(first, 0.05);
  CHECK(j["precision"].get<double>() == Approx(2.0 / 3.0));
  CHECK(j["recall"].get<double>() == Approx(2.0 / 3.0));
  CHECK(j["f1"].get<double>() == Approx(2.0 / 3.0));
  CHECK(j["false_alarm"]["rate"].get<double>() == Approx(1.0 / 3.0));
  CHECK(j["false_alarm"]["static_decided"].get<int>() == 3);
  CHECK(j["undecided_share"].get<double>() == Approx(1.0 / 7.0));
  CHECK(j["delay_frames"]["median"].get<double>() == 9.0);  // delays 10 20 10 4 6 8 -> sorted 4 6 8 10 10 20
  CHECK(j["delay_frames"]["max"].get<int>() == 20);
  CHECK(j["false_alarm"]["alpha_inside"].get<bool>());  // 1/3 with n = 3: the interval is wide

  const ClassificationCounts fin = countClassifications(r, ClassificationView::Final);
  CHECK(fin.n[1][1] == 3);
  CHECK(fin.n[1][0] == 0);
  CHECK(classificationJson(fin, 0.05)["recall"].get<double>() == 1.0);
  const ClassificationCounts all = countClassifications(r, ClassificationView::All);
  CHECK(all.n[1][0] + all.n[1][1] == 4);
}

TEST_CASE("classification.csv round trip", "[classification][unit]") {
  std::vector<ClassifiedFeature> r = {record(3, 0, false, MotionClass::Moving, 5, 15),
                                      record(9, 2, true, MotionClass::Undecided, 1, -1)};
  r[0].rec.reason = "behind";
  r[1].rec.T = NAN;
  r[1].rec.cause = "stale";
  const std::string path = "classification_roundtrip_test.csv";
  {
    std::ofstream f(path);
    for (std::size_t i = 0; i < classificationColumns().size(); ++i) f << (i ? "," : "") << classificationColumns()[i];
    f << "\n";
    for (const auto& c : r) f << classificationRow(c) << "\n";
  }
  const auto back = readClassificationCsv(path);
  std::remove(path.c_str());
  REQUIRE(back.size() == 2);
  CHECK(back[0].rec.id == 3);
  CHECK(back[0].rec.decision == MotionClass::Moving);
  CHECK(back[0].rec.reason == "behind");
  CHECK(back[0].rec.T == 1.5);
  CHECK(back[1].rec.attempt == 2);
  CHECK(back[1].truth_moving);
  CHECK(back[1].rec.decision == MotionClass::Undecided);
  CHECK(std::isnan(back[1].rec.T));
  CHECK(back[1].rec.reason.empty());
  CHECK(back[0].rec.cause.empty());
  CHECK(back[1].rec.cause == "stale");
}
