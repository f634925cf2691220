// `slambot plot` as a user meets it: PNGs from a real run folder, exit 2 with a message and
// no PNG on bad input, and the plotting script's chi-square quantiles and pose errors checked
// against reference values and against the scorer. Skipped (with a warning) only where
// Debian's /usr/bin/python3 with matplotlib is absent; tools/setup installs both.
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include "slam/planar/bailey_loop.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "tests/support/command.hpp"
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <vector>
#include <string>

namespace fs = std::filesystem;

namespace {

using Result = slambot_test::CommandResult;
Result shell(const std::string& cmd) { return slambot_test::runShell(cmd); }

const std::string kSource = SLAMBOT_SOURCE_DIR;
const std::string kScript = kSource + "/tools/plot/slambot_plot.py";

/// slambot with SLAMBOT_SOURCE_DIR pointing at this tree (the build folder may be anywhere).
Result slambot(const std::string& args) {
  return shell("SLAMBOT_SOURCE_DIR='" + kSource + "' " + std::string(SLAMBOT_BINARY) + " " + args);
}

bool havePlotting() {
  static const bool ok = shell("/usr/bin/python3 -c 'import numpy, matplotlib'").code == 0;
  return ok;
}

#define REQUIRE_PLOTTING()                                                                   \
  if (!havePlotting()) {                                                                     \
    WARN("skipped: /usr/bin/python3 with numpy and matplotlib is absent (tools/setup installs " \
         "python3-numpy and python3-matplotlib)");                                           \
    return;                                                                                  \
  }

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_plot_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

/// A valid PNG: the 8-byte signature, an IHDR chunk first, and more than a trivial size.
void checkPng(const fs::path& p) {
  INFO(p.string());
  REQUIRE(fs::is_regular_file(p));
  CHECK(fs::file_size(p) > 10000);
  std::ifstream in(p, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof head);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i) CHECK(static_cast<unsigned char>(head[i]) == signature[i]);
  CHECK(std::string(head + 12, 4) == "IHDR");
}

int countPngs(const fs::path& dir) {
  int n = 0;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().string().find(".png") != std::string::npos) ++n;
  return n;
}

/// Removes a folder at exit.
struct RemoveAtExit {
  fs::path dir;
  ~RemoveAtExit() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

/// One short run of room_static, shared by the tests below (removed at exit).
const fs::path& runFolder() {
  static const RemoveAtExit dir{[] {
    const fs::path d = scratch("run");
    const Result r = slambot("run " + kSource + "/scenarios/room_static.yaml --set duration=1 --out " + d.string());
    INFO(r.out);
    REQUIRE(r.code == 0);
    return d;
  }()};
  return dir.dir;
}

}  // namespace

TEST_CASE("plot of a run folder writes three valid PNGs", "[plot][tools]") {
  REQUIRE_PLOTTING();
  const fs::path& run = runFolder();
  const fs::path out = scratch("out");
  const Result r = slambot("plot " + run.string() + " --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* name : {"nees.png", "top_view.png", "pose_errors.png"}) checkPng(out / name);
  CHECK(countPngs(out) == 3);  // no temporary files left beside them

  SECTION("without --out the PNGs go into the run folder") {
    const Result r2 = slambot("plot " + run.string());
    INFO(r2.out);
    REQUIRE(r2.code == 0);
    checkPng(run / "nees.png");
  }
  SECTION("the script is found without SLAMBOT_SOURCE_DIR (beside or recorded by the build)") {
    const fs::path out2 = scratch("out_noenv");
    const Result r2 = shell("env -u SLAMBOT_SOURCE_DIR " + std::string(SLAMBOT_BINARY) + " plot " + run.string() +
                            " --out " + out2.string());
    INFO(r2.out);
    CHECK(r2.code == 0);
    CHECK(countPngs(out2) == 3);
    fs::remove_all(out2);
  }
  fs::remove_all(out);
}

TEST_CASE("plot: the pose errors it draws reproduce the scorer's NEES", "[plot][tools]") {
  REQUIRE_PLOTTING();
  // NEES recomputed from the TUM files and est_cam_cov.txt with the plot's error convention
  // must equal metrics.csv (relative 1e-6): the plotted errors and envelopes are the scored ones.
  const Result r = shell("/usr/bin/python3 " + kScript + " --check-errors " + runFolder().string());
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("ok") != std::string::npos);
}

TEST_CASE("plot: bad input exits 2 with a message naming the file and leaves no PNG", "[plot][tools]") {
  REQUIRE_PLOTTING();
  SECTION("missing folder") {
    const fs::path missing = scratch("missing");
    const Result r = slambot("plot " + missing.string());
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find(missing.string()) != std::string::npos);
    CHECK(r.out.find("no such folder") != std::string::npos);
    CHECK_FALSE(fs::exists(missing));
  }
  SECTION("missing file") {
    const fs::path dir = scratch("nocov");
    fs::copy(runFolder(), dir);
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") fs::remove(e.path());
    fs::remove(dir / "est_cam_cov.txt");
    const Result r = slambot("plot " + dir.string());
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("est_cam_cov.txt: missing") != std::string::npos);
    CHECK(countPngs(dir) == 0);
    fs::remove_all(dir);
  }
  SECTION("malformed CSV line") {
    const fs::path dir = scratch("badcsv");
    fs::copy(runFolder(), dir);
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".png") fs::remove(e.path());
    {
      std::ofstream f(dir / "metrics.csv", std::ios::app);
      f << "99,abc\n";
    }
    const Result r = slambot("plot " + dir.string());
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("metrics.csv:") != std::string::npos);
    CHECK(r.out.find("expected") != std::string::npos);
    CHECK(countPngs(dir) == 0);
    fs::remove_all(dir);
  }
  SECTION("Monte Carlo folder without a required column") {
    const fs::path dir = scratch("mc");
    fs::create_directories(dir);
    {
      std::ofstream f(dir / "anees.csv");
      f << "frame,t,runs,lower,upper,inside\n0,0.0,50,5.078,6.997,1\n";
      std::ofstream s(dir / "mc_summary.json");
      s << "{}\n";
    }
    const Result r = slambot("plot " + dir.string());
    INFO(r.out);
    CHECK(r.code == 2);
    CHECK(r.out.find("anees.csv:1: missing column 'anees_pose'") != std::string::npos);
    CHECK(countPngs(dir) == 0);
    fs::remove_all(dir);
  }
}

TEST_CASE("plot: a Monte Carlo folder gives the ANEES plot and the per-run histogram", "[plot][tools]") {
  REQUIRE_PLOTTING();
  const fs::path dir = scratch("mc_ok");
  fs::create_directories(dir);
  {
    // Bands of 50 runs (docs/consistency.md): pose [5.078, 6.997], position/orientation [2.360, 3.716].
    std::ofstream f(dir / "anees.csv");
    // The columns of `slambot mc` (sim/montecarlo.cpp); the plot reads them by name.
    f << "frame,t,runs,anees_pose,pose_lower,pose_upper,pose_inside,"
         "position_runs,anees_position,position_lower,position_upper,position_inside,"
         "orientation_runs,anees_orientation,orientation_lower,orientation_upper,orientation_inside\n";
    for (int k = 0; k < 60; ++k)
      f << k << "," << k / 30.0 << ",50," << 6.0 + 0.02 * k << ",5.078,6.997,1,50," << 3.0 - 0.005 * k
        << ",2.360,3.716,1,50," << 3.0 + 0.01 * k << ",2.360,3.716,1\n";
    std::ofstream s(dir / "mc_summary.json");
    s << "{\"scenario\": \"room_static\", \"runs\": [";
    for (int i = 0; i < 20; ++i) s << (i ? "," : "") << "{\"mean_nees\": {\"pose\": " << 4.0 + 0.2 * i << "}}";
    s << "]}\n";
  }
  const Result r = slambot("plot " + dir.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  checkPng(dir / "anees.png");
  checkPng(dir / "nees_histogram.png");
  fs::remove_all(dir);
}

TEST_CASE("plot: a Monte Carlo sweep folder gives sweep.png, a 2-key grid with categorical values too",
          "[plot][tools][sweep]") {
  REQUIRE_PLOTTING();
  const fs::path dir = scratch("mc_sweep");
  // A grid: a categorical first key (the x axis gets the names), one line per value of the second.
  Result r = slambot("mc " + kSource + "/scenarios/room_static.yaml --runs 2 --set duration=1 "
                     "--sweep estimator.type=monoslam,monoslambot --sweep sensor.pixel_sigma_px=0.5,1 --no-plot --out " +
                     dir.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(countPngs(dir) == 0);
  r = slambot("plot " + dir.string());
  REQUIRE(r.code == 0);
  checkPng(dir / "sweep.png");
  CHECK(countPngs(dir) == 1);  // recognised as a sweep, not as a batch or a run
  std::ifstream marker(dir / ".slambot-output.json");
  const std::string m((std::istreambuf_iterator<char>(marker)), std::istreambuf_iterator<char>());
  CHECK(m.find("\"sweep.png\"") != std::string::npos);

  // A broken table is bad input: exit 2, the file named, no PNG.
  fs::remove(dir / "sweep.png");
  { std::ofstream(dir / "sweep.csv") << "point,estimator.type,sensor.pixel_sigma_px\n0,monoslam,0.5\n"; }
  r = slambot("plot " + dir.string());
  CHECK(r.code == 2);
  CHECK(r.out.find("sweep.csv:1: missing column") != std::string::npos);
  CHECK(countPngs(dir) == 0);
  fs::remove_all(dir);
}

TEST_CASE("plot: chi-square quantiles of the script match reference values", "[plot][tools][unit]") {
  if (shell("test -x /usr/bin/python3").code != 0) {
    WARN("skipped: /usr/bin/python3 is absent");
    return;
  }
  // chi2_0.025(6) = 1.2373, chi2_0.975(6) = 14.4494, chi2_0.025(300) = 253.912,
  // chi2_0.975(300) = 349.874 and others, to their last printed digit; and cdf(quantile(p)) = p.
  const Result r = shell("/usr/bin/python3 " + kScript + " --self-test");
  INFO(r.out);
  CHECK(r.code == 0);
  CHECK(r.out.find("MISMATCH") == std::string::npos);
  CHECK(r.out.find("chi2_0.975(300) = 349.87") != std::string::npos);
}

TEST_CASE("plot --compare draws the error envelopes of several batches in one PNG", "[plot][tools]") {
  REQUIRE_PLOTTING();
  const fs::path root = scratch("compare");
  const std::string sc = kSource + "/scenarios/room_static.yaml --runs 2 --jobs 2 --set duration=1";
  for (const char* t : {"dead_reckoning", "monoslam"}) {
    const Result r = slambot("mc " + sc + " --set estimator.type=" + t + " --out " + (root / t).string());
    INFO(r.out);
    REQUIRE(r.code == 0);
  }
  const std::string dirs = (root / "dead_reckoning").string() + " " + (root / "monoslam").string();
  Result r = slambot("plot --compare " + dirs + " --out " + (root / "fig").string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  checkPng(root / "fig" / "error_envelope.png");
  checkPng(root / "fig" / "anees_compare.png");  // the batches' pose ANEES in one figure
  // Several folders without --compare, or --compare without --out: exit 2, nothing drawn.
  r = slambot("plot " + dirs);
  CHECK(r.code == 2);
  CHECK(r.out.find("--compare") != std::string::npos);
  r = slambot("plot --compare " + dirs);
  CHECK(r.code == 2);
  // A folder that is not a batch is named.
  r = slambot("plot --compare " + (root / "fig").string() + " --out " + (root / "fig2").string());
  CHECK(r.code == 2);
  CHECK(r.out.find("runs/") != std::string::npos);
  CHECK(!fs::exists(root / "fig2" / "error_envelope.png"));
  fs::remove_all(root);
}

TEST_CASE("plot: a Monte Carlo folder names its worst run", "[plot][tools]") {
  // A pooled ANEES can sit in its band while one run is far out (issue "What a new user
  // tripped over"): the plot names the run with the largest mean pose NEES, by its "run".
  REQUIRE_PLOTTING();
  const fs::path dir = scratch("mc_worst");
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "anees.csv");
    f << "frame,t,runs,anees_pose,pose_lower,pose_upper,pose_inside\n";
    for (int k = 0; k < 30; ++k) f << k << "," << k / 30.0 << ",6,6.0,3.4,9.3,1\n";
    std::ofstream s(dir / "mc_summary.json");
    s << "{\"scenario\": \"room_static\", \"anees\": {\"pose\": {\"pooled\": 5.96}}, \"runs\": [";
    const double nees[] = {5.1, 5.6, 4.9, 10.2, 5.3, 4.7};
    for (int i = 0; i < 6; ++i) s << (i ? "," : "") << "{\"run\": " << 10 + i << ", \"mean_nees\": {\"pose\": " << nees[i] << "}}";
    s << "]}\n";
  }
  const Result r = slambot("plot " + dir.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(r.out.find("worst run     13: mean pose NEES 10.2") != std::string::npos);
  checkPng(dir / "anees.png");
  checkPng(dir / "nees_histogram.png");
  fs::remove_all(dir);
}

TEST_CASE("a run folder's world.json holds the walls and obstacles, and the top view draws them", "[cli][plot]") {
  REQUIRE_PLOTTING();
  // Before: the top view had no walls (issue 21), and the run wrote nothing of the world.
  const fs::path out = scratch("world");
  Result r = slambot("run " + kSource + "/scenarios/room_static.yaml --set duration=1 --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  std::ifstream in(out / "world.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(text.find("\"north\"") != std::string::npos);
  CHECK(text.find("\"pillar\"") != std::string::npos);
  CHECK(text.find("\"circle\"") != std::string::npos);
  r = shell("/usr/bin/python3 " + kScript + " " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  checkPng(out / "top_view.png");
  // A folder of an older slambot without world.json still plots.
  fs::remove(out / "world.json");
  fs::remove(out / "top_view.png");
  r = shell("/usr/bin/python3 " + kScript + " " + out.string());
  CHECK(r.code == 0);
  checkPng(out / "top_view.png");
  fs::remove_all(out);
}

namespace {

/// Rows of a CSV file split at commas (slambot's CSVs have no quoting), header first.
std::vector<std::vector<std::string>> csvRows(const fs::path& p) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(p);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      cells.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    rows.push_back(cells);
  }
  return rows;
}

int column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  FAIL("no column " << name);
  return -1;
}

}  // namespace

TEST_CASE("plot: a MonoSLAMBOT run gets its trackers in the top view and a classification timeline",
          "[plot][tools]") {
  REQUIRE_PLOTTING();
  const fs::path run = scratch("bot_run"), out = scratch("bot_out");
  Result r = slambot("run " + kSource + "/scenarios/blind_spot.yaml --set duration=6 --out " + run.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  r = slambot("plot " + run.string() + " --out " + out.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  for (const char* name : {"nees.png", "top_view.png", "pose_errors.png", "classification.png"}) checkPng(out / name);
  CHECK(countPngs(out) == 4);

  // What the top view drew, against trackers.csv: every tracker's paths, and an ellipse at
  // every frame divisible by 15 where the tracker has a finite estimate.
  const auto t = csvRows(run / "trackers.csv");
  REQUIRE(t.size() > 1);
  const int c_id = column(t[0], "id"), c_frame = column(t[0], "frame"), c_obj = column(t[0], "object"),
            c_fin = column(t[0], "finite"), c_cov = column(t[0], "cov_x_x");
  std::set<std::string> ids, on_objects;
  int ellipses = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const auto& row = t[i];
    ids.insert(row[static_cast<std::size_t>(c_id)]);
    if (std::stoi(row[static_cast<std::size_t>(c_obj)]) >= 0) on_objects.insert(row[static_cast<std::size_t>(c_id)]);
    if (row[static_cast<std::size_t>(c_fin)] == "1" && !row[static_cast<std::size_t>(c_cov)].empty() &&
        std::stoi(row[static_cast<std::size_t>(c_frame)]) % 15 == 0)
      ++ellipses;
  }
  CHECK(on_objects.size() > 0);
  CHECK(ellipses > 0);
  CHECK(r.out.find("top view      " + std::to_string(ids.size()) + " trackers (" + std::to_string(on_objects.size()) +
                   " on moving objects), " + std::to_string(ellipses) + " 3-sigma ellipses (every 15 frames)") !=
        std::string::npos);
  // The timeline has one row per classified feature.
  const auto c = csvRows(run / "classification.csv");
  REQUIRE(c.size() > 1);
  std::set<std::string> classified;
  for (std::size_t i = 1; i < c.size(); ++i) classified.insert(c[i][0]);
  CHECK(r.out.find("classification " + std::to_string(classified.size()) + " features, " +
                   std::to_string(c.size() - 1) + " records") != std::string::npos);
  fs::remove_all(run);
  fs::remove_all(out);
}

TEST_CASE("plot: a planar batch gets heading_sigma.png, its bins equal to the Monte Carlo harness's", "[plot][tools]") {
  // Bailey's study (docs/planar-slam.md sec. 13.2) through the CLI: `slambot mc bailey_loop`
  // (50 runs, seed 1, ekf_slam) and `slambot plot`, whose heading-sigma table bins the frames by
  // the runs' mean filter heading sd read from runs/*/metrics.csv. The same bins from the slam
  // library's own harness (runBaileyMonteCarlo + binAnees, which scores the filters without the
  // CLI) must hold the same frames and mean ANEES (the CLI and the harness give the same runs,
  // sec. 15.2). About 3 s.
  REQUIRE_PLOTTING();
  const fs::path dir = scratch("heading_sigma");
  RemoveAtExit cleanup{dir};
  const Result mc = slambot("mc " + kSource + "/scenarios/bailey_loop.yaml --runs 50 --seed 1 --out " + dir.string());
  INFO(mc.out);
  REQUIRE(mc.code == 0);
  const Result r = slambot("plot " + dir.string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  checkPng(dir / "heading_sigma.png");
  // "heading sigma filter  1.5- 2.0 deg:   671 frames, ANEES 4.08, above the band 0.635"
  std::map<double, std::pair<int, double>> printed;
  std::istringstream lines(r.out);
  for (std::string l; std::getline(lines, l);) {
    double lo = 0, hi = 0, anees = 0, share = 0;
    int frames = 0;
    if (std::sscanf(l.c_str(), "heading sigma filter %lf-%lf deg: %d frames, ANEES %lf, above the band %lf", &lo, &hi,
                    &frames, &anees, &share) == 5)
      printed[lo] = {frames, anees};
  }
  slam::PlanarMonteCarloOptions o;
  o.runs = 50;
  o.seed = 1;
  const slam::PlanarMonteCarloResult h = slam::runBaileyMonteCarlo(slam::BaileyLoopConfig{}, slam::Linearisation::Standard, o);
  std::vector<double> deg(h.heading_sigma.size()), edges;
  for (std::size_t k = 0; k < deg.size(); ++k) deg[k] = h.heading_sigma[k] * 180.0 / M_PI;
  for (int b = 0; b <= 8; ++b) edges.push_back(0.5 * b);
  int compared = 0;
  for (const slam::PlanarAneesBin& bin : slam::binAnees(h, deg, edges)) {
    if (bin.steps == 0) continue;
    INFO("bin " << bin.low << "-" << bin.high << " deg: harness " << bin.steps << " steps, ANEES " << bin.mean_anees);
    REQUIRE(printed.count(bin.low));
    CHECK(printed[bin.low].first == bin.steps);
    CHECK(printed[bin.low].second == Approx(bin.mean_anees).epsilon(0.005));  // printed to 3 digits
    ++compared;
  }
  CHECK(compared >= 4);
  CHECK(compared == static_cast<int>(printed.size()));
}
