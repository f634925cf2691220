// What `slambot run`, `replay` and `mc` tell a user of a dynamic scene (issue 17): the tracker
// ANEES and the classification summary on stdout, agreeing with the JSON, and trackers.csv,
// from which each tracker's NEES can be recomputed.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/command.hpp"
#include "tests/support/files.hpp"

namespace fs = std::filesystem;

namespace {

using Result = slambot_test::CommandResult;
Result run(const std::string& args) { return slambot_test::runSlambot(args); }

const std::string kScenarios = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_runout_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

using slambot_test::slurp;

/// A CSV file as its header and rows of cells (no quoting: slambot's CSVs have none).
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    FAIL("no column " << name);
    return -1;
  }
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

Csv readCsv(const fs::path& p) {
  Csv c;
  std::ifstream in(p);
  std::string line;
  REQUIRE(std::getline(in, line));
  c.header = split(line);
  while (std::getline(in, line)) c.rows.push_back(split(line));
  return c;
}

std::string num(const nlohmann::json& v, const char* fmt = "%.3f") {
  if (v.is_null()) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, fmt, v.get<double>());
  return b;
}

/// The line printClassification writes for one view, built from the JSON it came from.
std::string classificationLine(const nlohmann::json& v, const char* view) {
  const auto& fa = v["false_alarm"];
  char b[512];
  std::snprintf(b, sizeof b,
                "  %-11s precision %s, recall %s, false alarms %s (%lld of %lld static decided; 95%% CI [%s, %s], "
                "alpha %s), undecided %s of %lld records\n",
                view, num(v["precision"]).c_str(), num(v["recall"]).c_str(), num(fa["rate"], "%.4f").c_str(),
                fa["alarms"].get<long long>(), fa["static_decided"].get<long long>(), num(fa["ci95"][0], "%.4f").c_str(),
                num(fa["ci95"][1], "%.4f").c_str(), fa["alpha_inside"].get<bool>() ? "inside" : "outside",
                num(v["undecided_share"]).c_str(), v["records"].get<long long>());
  return b;
}

}  // namespace

TEST_CASE("run prints tracker ANEES and classification as in summary.json, and trackers.csv gives back each NEES",
          "[cli][scenario]") {
  // blind_spot: MonoSLAMBOT (classifier and trackers on the true camera) with two walkers, 6 s.
  const fs::path dir = scratch("run");
  const fs::path out = dir / "run";
  const std::string set = " --set duration=6";
  const Result r = run("run " + kScenarios + "blind_spot.yaml --out " + out.string() + set);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  REQUIRE(j.contains("trackers"));
  REQUIRE(j.contains("classification"));
  const long long values = j["mean_nees"]["tracker_values"].get<long long>();
  REQUIRE(values > 50);

  // stdout: the same figures in the same rounding as the other lines of `run`.
  CHECK(r.out.find("tracker ANEES " + num(j["mean_nees"]["tracker"]) + " (6 dof, over " + std::to_string(values) +
                   " tracker-frames), RMSE position " + num(j["tracker_rmse"]["position_m"], "%.4f") +
                   " m, velocity " + num(j["tracker_rmse"]["velocity_mps"], "%.4f") + " m/s\n") != std::string::npos);
  CHECK(r.out.find("classifier    ray_bundle, alpha 0.01;") != std::string::npos);
  CHECK(r.out.find(classificationLine(j["classification"]["first"], "first")) != std::string::npos);
  CHECK(r.out.find(classificationLine(j["classification"]["final"], "final")) != std::string::npos);

  // trackers.csv: recompute every NEES from the estimate, the covariance and the truth.
  REQUIRE(j["files"].contains("trackers.csv"));
  const Csv t = readCsv(out / "trackers.csv");
  REQUIRE(t.header.size() == 5 + 6 + 21 + 6 + 1);
  CHECK(t.header[11] == "cov_x_x");
  CHECK(t.header[12] == "cov_x_y");
  CHECK(t.header[31] == "cov_vz_vz");
  const int c_frame = t.col("frame"), c_x = t.col("x"), c_cov = t.col("cov_x_x"), c_true = t.col("true_x"),
            c_nees = t.col("nees"), c_obj = t.col("object");
  long long scored = 0, on_objects = 0;
  double sum = 0.0, worst = 0.0;
  std::map<int, int> rows_per_frame;
  std::map<int, double> nees_per_frame;
  for (const auto& row : t.rows) {
    REQUIRE(row.size() == t.header.size());
    const int frame = std::stoi(row[static_cast<std::size_t>(c_frame)]);
    ++rows_per_frame[frame];
    on_objects += std::stoi(row[static_cast<std::size_t>(c_obj)]) >= 0 ? 1 : 0;
    if (row[static_cast<std::size_t>(c_nees)].empty()) continue;
    Eigen::Matrix<double, 6, 1> est, truth;
    Eigen::Matrix<double, 6, 6> P;
    int k = c_cov;
    for (int a = 0; a < 6; ++a) {
      est(a) = std::stod(row[static_cast<std::size_t>(c_x + a)]);
      truth(a) = std::stod(row[static_cast<std::size_t>(c_true + a)]);
      for (int b = a; b < 6; ++b) P(a, b) = P(b, a) = std::stod(row[static_cast<std::size_t>(k++)]);
    }
    const Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt(P);
    REQUIRE(llt.info() == Eigen::Success);
    const Eigen::Matrix<double, 6, 1> z = llt.matrixL().solve(truth - est);
    const double nees = std::stod(row[static_cast<std::size_t>(c_nees)]);
    worst = std::max(worst, std::abs(z.squaredNorm() - nees) / nees);
    sum += nees;
    nees_per_frame[frame] += nees;
    ++scored;
  }
  CHECK(worst < 1e-9);
  CHECK(on_objects > 0);
  CHECK(scored == values);
  CHECK(sum / static_cast<double>(scored) == Approx(j["mean_nees"]["tracker"].get<double>()).epsilon(1e-12));
  // Per frame: as many rows as metrics.csv counts trackers, and their NEES sum is its sum.
  const Csv m = readCsv(out / "metrics.csv");
  const int m_frame = m.col("frame"), m_trackers = m.col("trackers"), m_sum = m.col("tracker_nees_sum");
  int frames_with_trackers = 0;
  for (const auto& row : m.rows) {
    const int frame = std::stoi(row[static_cast<std::size_t>(m_frame)]);
    const int n = std::stoi(row[static_cast<std::size_t>(m_trackers)]);
    INFO("frame " << frame);
    CHECK(rows_per_frame[frame] == n);
    frames_with_trackers += n > 0 ? 1 : 0;
    CHECK(nees_per_frame[frame] == Approx(std::stod(row[static_cast<std::size_t>(m_sum)])).epsilon(1e-12).margin(1e-12));
  }
  CHECK(frames_with_trackers > 10);

  // replay of the simulated folder writes the same trackers.csv, byte for byte.
  const fs::path sim = dir / "sim", rep = dir / "replay";
  REQUIRE(run("simulate " + kScenarios + "blind_spot.yaml --out " + sim.string() + set).code == 0);
  const Result rr = run("replay " + sim.string() + " --out " + rep.string());
  INFO(rr.out);
  REQUIRE(rr.code == 0);
  CHECK(slurp(rep / "trackers.csv") == slurp(out / "trackers.csv"));
  fs::remove_all(dir);
}

TEST_CASE("run without trackers prints no tracker or classification line and writes no trackers.csv",
          "[cli][scenario]") {
  const fs::path dir = scratch("static");
  const Result r = run("run " + kScenarios + "room_static.yaml --out " + (dir / "o").string() + " --set duration=1");
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("tracker ANEES") == std::string::npos);
  CHECK(r.out.find("classifier ") == std::string::npos);
  CHECK_FALSE(fs::exists(dir / "o" / "trackers.csv"));
  fs::remove_all(dir);
}

TEST_CASE("mc prints the pooled classification summary as in mc_summary.json", "[cli][scenario]") {
  const fs::path dir = scratch("mc");
  const fs::path out = dir / "mc";
  const Result r =
      run("mc " + kScenarios + "blind_spot.yaml --runs 2 --jobs 2 --out " + out.string() + " --set duration=4");
  INFO(r.out);
  REQUIRE(r.code == 0);
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "mc_summary.json"));
  REQUIRE(j.contains("classification"));
  CHECK(r.out.find("classifier    alpha 0.01, pooled over 2 runs;") != std::string::npos);
  CHECK(r.out.find(classificationLine(j["classification"]["first"], "first")) != std::string::npos);
  CHECK(r.out.find(classificationLine(j["classification"]["final"], "final")) != std::string::npos);
  const auto& t = j["anees"]["tracker"];
  REQUIRE(t["values"].get<long long>() > 0);
  CHECK(r.out.find("tracker       " + std::string(7 - std::min<std::size_t>(7, num(t["pooled"]).size()), ' ') +
                   num(t["pooled"]) + "   (6 dof, pooled over " + std::to_string(t["values"].get<long long>()) +
                   " values)") != std::string::npos);
  // The runs of a batch do not write trackers.csv.
  CHECK_FALSE(fs::exists(out / "runs" / "run_0000" / "trackers.csv"));
  fs::remove_all(dir);
}
