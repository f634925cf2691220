#pragma once
// Scores of the moving-feature classification against truth: per classification record the
// true label at its decision, the confusion matrix (truth static/moving x decided
// static/moving/undecided), precision, recall and F1 of `moving`, the false-alarm rate on
// static features with its exact binomial (Clopper-Pearson) interval, decision delays and
// the undecided share. One run or many pooled (docs/classification.md, "Scoring").

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "slam/classify/feature_classifier.hpp"

namespace sim {

/// A feature counts as moving in a classification when its true speed exceeds this at any
/// frame it was observed in while being classified [m/s] (objects that stand still, before
/// `start_after` or stopped at a wall, are static).
constexpr double kMovingSpeed = 0.01;

/// One classification record with the truth over its window (first observation to decision).
struct ClassifiedFeature {
  slam::ClassificationRecord rec;
  bool truth_moving = false;
  double truth_speed = 0.0;  ///< top true speed over the window [m/s]
  int object = -1;           ///< -1: a static point of the world, else the object index
};

/// Counts over a set of records.
struct ClassificationCounts {
  /// n[truth][decided]: truth 0 static, 1 moving; decided 0 static, 1 moving, 2 undecided.
  long long n[2][3] = {{0, 0, 0}, {0, 0, 0}};
  std::vector<int> delays;  ///< decision_frame - first_frame of the decided records [frames]
  void add(const ClassifiedFeature& f);
  void add(const ClassificationCounts& o);
};

/// Which records are counted: `first` the first classification of each feature (the test's
/// calibration and decision delay), `final` each feature's last one, as it stands at the end
/// of the run, `all` every record including re-tests.
enum class ClassificationView { First, Final, All };
ClassificationCounts countClassifications(const std::vector<ClassifiedFeature>& records, ClassificationView view);

/// Exact (Clopper-Pearson) two-sided interval of a binomial proportion k / n at confidence c;
/// [0, 1] for n = 0.
std::pair<double, double> binomialInterval(long long k, long long n, double confidence = 0.95);

/// The figures of a set of counts: confusion, precision, recall, F1 (moving is positive; over
/// decided records), false-alarm rate (static decided moving / static decided) with its
/// 95% interval beside alpha and whether alpha lies in it, undecided share, delay statistics.
nlohmann::json classificationJson(const ClassificationCounts& c, double alpha);

/// classification.csv columns, in order.
const std::vector<std::string>& classificationColumns();
/// One row of classification.csv (no newline).
std::string classificationRow(const ClassifiedFeature& f);
/// Reads a classification.csv; throws std::runtime_error naming file:line on a bad row.
std::vector<ClassifiedFeature> readClassificationCsv(const std::string& path);

}  // namespace sim
