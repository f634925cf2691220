#include "sim/scoring/classification.hpp"

#include <algorithm>
#include <boost/math/distributions/beta.hpp>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "sim/output_dir.hpp"
#include "sim/simulate_output.hpp"

namespace sim {

namespace {
int decidedIndex(slam::MotionClass c) {
  return c == slam::MotionClass::Static ? 0 : c == slam::MotionClass::Moving ? 1 : 2;
}
}  // namespace

void ClassificationCounts::add(const ClassifiedFeature& f) {
  const int d = decidedIndex(f.rec.decision);
  ++n[f.truth_moving ? 1 : 0][d];
  if (d < 2) delays.push_back(f.rec.decision_frame - f.rec.first_frame);
}

void ClassificationCounts::add(const ClassificationCounts& o) {
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 3; ++j) n[i][j] += o.n[i][j];
  delays.insert(delays.end(), o.delays.begin(), o.delays.end());
}

ClassificationCounts countClassifications(const std::vector<ClassifiedFeature>& records, ClassificationView view) {
  ClassificationCounts c;
  if (view == ClassificationView::Final) {
    std::map<int, const ClassifiedFeature*> last;
    for (const ClassifiedFeature& f : records) {
      const auto it = last.find(f.rec.id);
      if (it == last.end() || it->second->rec.attempt < f.rec.attempt) last[f.rec.id] = &f;
    }
    for (const auto& [id, f] : last) c.add(*f);
    return c;
  }
  for (const ClassifiedFeature& f : records)
    if (view == ClassificationView::All || f.rec.attempt == 0) c.add(f);
  return c;
}

std::pair<double, double> binomialInterval(long long k, long long n, double confidence) {
  if (n <= 0) return {0.0, 1.0};
  const double a = 1.0 - confidence;
  const double kk = static_cast<double>(k), nn = static_cast<double>(n);
  const double lo = k == 0 ? 0.0 : boost::math::quantile(boost::math::beta_distribution<double>(kk, nn - kk + 1.0), a / 2);
  const double hi = k == n ? 1.0 : boost::math::quantile(boost::math::beta_distribution<double>(kk + 1.0, nn - kk), 1 - a / 2);
  return {lo, hi};
}

namespace {
nlohmann::json ratio(long long k, long long n) {
  return n > 0 ? nlohmann::json(static_cast<double>(k) / static_cast<double>(n)) : nlohmann::json(nullptr);
}
}  // namespace

nlohmann::json classificationJson(const ClassificationCounts& c, double alpha) {
  const auto& n = c.n;
  const long long tp = n[1][1], fp = n[0][1], fn = n[1][0], tn = n[0][0];
  const long long total = n[0][0] + n[0][1] + n[0][2] + n[1][0] + n[1][1] + n[1][2];
  nlohmann::json j;
  j["confusion"] = {{"truth_static", {{"static", n[0][0]}, {"moving", n[0][1]}, {"undecided", n[0][2]}}},
                    {"truth_moving", {{"static", n[1][0]}, {"moving", n[1][1]}, {"undecided", n[1][2]}}}};
  j["records"] = total;
  const nlohmann::json precision = ratio(tp, tp + fp), recall = ratio(tp, tp + fn);
  j["precision"] = precision;
  j["recall"] = recall;
  j["f1"] = (tp > 0) ? nlohmann::json(2.0 * static_cast<double>(tp) / static_cast<double>(2 * tp + fp + fn))
                     : nlohmann::json(nullptr);
  const auto ci = binomialInterval(fp, fp + tn);
  j["false_alarm"] = {{"rate", ratio(fp, fp + tn)}, {"alarms", fp}, {"static_decided", fp + tn},
                      {"ci95", {ci.first, ci.second}}, {"alpha", alpha},
                      {"alpha_inside", fp + tn > 0 && alpha >= ci.first && alpha <= ci.second}};
  j["undecided_share"] = ratio(n[0][2] + n[1][2], total);
  if (c.delays.empty()) {
    j["delay_frames"] = nullptr;
  } else {
    std::vector<int> d = c.delays;
    std::sort(d.begin(), d.end());
    double sum = 0.0;
    for (int v : d) sum += v;
    // Nearest-rank p90; the median averages the two middle values of an even count.
    const std::size_t m = d.size();
    const double median = m % 2 ? d[m / 2] : 0.5 * (d[m / 2 - 1] + d[m / 2]);
    const int p90 = d[static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(m))) - 1];
    j["delay_frames"] = {{"mean", sum / static_cast<double>(m)}, {"median", median}, {"p90", p90},
                         {"max", d.back()}, {"n", d.size()}};
  }
  return j;
}

const std::vector<std::string>& classificationColumns() {
  static const std::vector<std::string> c = {
      "id", "attempt", "object", "truth", "truth_speed", "first_frame", "last_frame", "decision_frame", "delay",
      "decision", "given_up", "reason", "rays", "parallax_deg", "T", "dof", "threshold", "cause"};
  return c;
}

std::string classificationRow(const ClassifiedFeature& f) {
  const slam::ClassificationRecord& r = f.rec;
  char buf[512];
  const int delay = r.decision_frame >= 0 ? r.decision_frame - r.first_frame : -1;
  std::snprintf(buf, sizeof buf, "%d,%d,%d,%s,%.9g,%d,%d,%d,%d,%s,%d,%s,%d,%.9g,%.17g,%d,%.17g,%s", r.id, r.attempt,
                f.object, f.truth_moving ? "moving" : "static", f.truth_speed, r.first_frame, r.last_frame,
                r.decision_frame, delay, slam::motionClassName(r.decision), r.given_up ? 1 : 0,
                r.reason.empty() ? "-" : r.reason.c_str(), r.rays, r.parallax_deg, r.T, r.dof, r.threshold,
                r.cause.empty() ? "-" : r.cause.c_str());
  return buf;
}

std::vector<ClassifiedFeature> readClassificationCsv(const std::string& path) {
  std::vector<ClassifiedFeature> out;
  for (const CsvRow& row : readCsvRows(path, classificationColumns().size(), "classification.csv")) {
    const std::vector<std::string>& v = row.cells;
    try {
      ClassifiedFeature f;
      f.rec.id = std::stoi(v[0]);
      f.rec.attempt = std::stoi(v[1]);
      f.object = std::stoi(v[2]);
      if (v[3] != "static" && v[3] != "moving") throw std::invalid_argument("truth");
      f.truth_moving = v[3] == "moving";
      f.truth_speed = std::stod(v[4]);
      f.rec.first_frame = std::stoi(v[5]);
      f.rec.last_frame = std::stoi(v[6]);
      f.rec.decision_frame = std::stoi(v[7]);
      f.rec.decision = v[9] == "static" ? slam::MotionClass::Static
                       : v[9] == "moving" ? slam::MotionClass::Moving : slam::MotionClass::Undecided;
      f.rec.given_up = v[10] == "1";
      f.rec.reason = v[11] == "-" ? "" : v[11];
      f.rec.rays = std::stoi(v[12]);
      f.rec.parallax_deg = std::stod(v[13]);
      f.rec.T = std::stod(v[14]);
      f.rec.dof = std::stoi(v[15]);
      f.rec.threshold = std::stod(v[16]);
      f.rec.cause = v[17] == "-" ? "" : v[17];
      out.push_back(f);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(row.line) + ": malformed classification row");
    }
  }
  return out;
}

}  // namespace sim
