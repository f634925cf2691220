// The planar robot through the testbed (docs/planar-slam.md, section 15): the scenario files
// huang_circles and bailey_loop, their schema errors by place, the filters made by the factory
// and fed by the event stream agreeing with the planar Monte Carlo harness on the same runs,
// the batch's 3-dof pose and 2-dof landmark ANEES, and its bytes for any thread count.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/montecarlo.hpp"
#include "sim/planar/planar_observe.hpp"
#include "sim/scenario_loader.hpp"
#include "slam/planar/planar_monte_carlo.hpp"
#include "tests/support/files.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kHuang = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/huang_circles.yaml";
const std::string kBailey = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/bailey_loop.yaml";

std::string allErrors(const sim::LoadResult& r) {
  std::string s;
  for (const auto& e : r.errors) s += sim::formatDiagnostic(e) + "\n";
  return s;
}

sim::Scenario loadFile(const std::string& path, const std::vector<std::string>& overrides = {}) {
  const sim::LoadResult r = sim::loadScenarioFile(path, overrides);
  INFO(allErrors(r));
  REQUIRE(r.ok());
  return *r.scenario;
}

std::string errorsOf(const std::string& path, const std::vector<std::string>& overrides) {
  const sim::LoadResult r = sim::loadScenarioFile(path, overrides);
  REQUIRE_FALSE(r.ok());
  return allErrors(r);
}

fs::path scratch(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("slambot_planar_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

// Per frame, the mean over runs of the pose NEES of the runs through runEstimator (NaN where a
// run has none), and the largest relative difference to the harness's ANEES over the frames
// where both are defined; *compared counts them.
double worstDifference(const sim::Scenario& s, int runs, const slam::PlanarMonteCarloResult& h, int* compared) {
  std::vector<double> sum(static_cast<std::size_t>(s.frameCount()), 0.0);
  for (int run = 0; run < runs; ++run) {
    sim::RunOptions o;
    o.run = static_cast<std::uint64_t>(run);
    const sim::RunResult r = sim::runEstimator(s, o);
    REQUIRE(r.frames.size() == sum.size());
    REQUIRE(r.planar);
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] += r.frames[k].nees_pose;
  }
  REQUIRE(h.anees.size() == sum.size());
  double worst = 0.0;
  *compared = 0;
  for (std::size_t k = 0; k < sum.size(); ++k) {
    const double a = sum[k] / runs;
    if (std::isnan(h.anees[k]) || std::isnan(a)) continue;
    worst = std::max(worst, std::abs(a - h.anees[k]) / h.anees[k]);
    ++*compared;
  }
  return worst;
}

}  // namespace

TEST_CASE("huang_circles through the factory and the event stream gives the harness's ANEES", "[planar][scenario]") {
  // 4 runs x 120 steps, seed 1, every planar type: the same runs (same streams), the same
  // filter code; only the scoring path differs (the truth as a 3D pose, the heading from it).
  const int runs = 4;
  slam::HuangCircleConfig c;
  c.steps = 120;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = runs;
  mc.seed = 1;
  slam::FastSlamOptions fo;
  fo.particles = 300;
  fo.resample_threshold = 0.5;
  struct Case {
    const char* type;
    slam::PlanarMonteCarloResult harness;
  };
  const std::vector<Case> cases = {
      {"ekf_slam", slam::runHuangMonteCarlo(c, slam::Linearisation::Standard, mc)},
      {"ideal_ekf", slam::runHuangMonteCarlo(c, slam::Linearisation::Ideal, mc)},
      {"fej_ekf", slam::runHuangMonteCarlo(c, slam::Linearisation::FirstEstimates, mc)},
      {"oc_ekf", slam::runHuangMonteCarlo(c, slam::Linearisation::ObservabilityConstrained, mc)},
      {"robocentric_ekf", slam::runHuangMonteCarloRobocentric(c, mc)},
      {"fastslam", slam::runHuangMonteCarloFastSlam(c, fo, mc)},
  };
  for (const Case& k : cases) {
    INFO(k.type);
    const sim::Scenario s = loadFile(kHuang, {"duration=120", std::string("estimator.type=") + k.type});
    int compared = 0;
    const double worst = worstDifference(s, runs, k.harness, &compared);
    CHECK(compared == 119);  // steps 2..120 (steps 0 and 1 have a singular pose covariance)
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("bailey_loop through the factory and the event stream gives the harness's ANEES", "[planar][scenario]") {
  // 3 runs, the first 40 s (201 scans), seed 1. The held controls are integrated over the
  // difference of the sample times, not the harness's dt: agreement to rounding, not bits.
  const int runs = 3;
  slam::BaileyLoopConfig c;
  slam::PlanarMonteCarloOptions mc;
  mc.runs = runs;
  mc.seed = 1;
  for (const auto& [type, lin] : {std::pair<const char*, slam::Linearisation>{"ekf_slam", slam::Linearisation::Standard},
                                  {"ideal_ekf", slam::Linearisation::Ideal}}) {
    INFO(type);
    const sim::Scenario s = loadFile(kBailey, {"duration=40", std::string("estimator.type=") + type});
    REQUIRE(s.frameCount() == 201);
    slam::PlanarMonteCarloResult h = slam::runBaileyMonteCarlo(c, lin, mc);
    h.anees.resize(201);
    int compared = 0;
    const double worst = worstDifference(s, runs, h, &compared);
    CHECK(compared == 200);
    CHECK(worst < 1e-6);
  }
}

TEST_CASE("a planar batch scores the pose in 3 dof and the landmarks in 2, the same bytes for 1 and 2 threads",
          "[planar][scenario][montecarlo]") {
  for (const char* type : {"ekf_slam", "fastslam"}) {
    INFO(type);
    const std::vector<std::string> ov = {"duration=60", std::string("estimator.type=") + type,
                                         "estimator.fastslam.particles=50"};
    const sim::Scenario s = loadFile(kHuang, ov);
    const fs::path a = scratch(std::string("jobs1_") + type), b = scratch(std::string("jobs2_") + type);
    sim::BatchOptions o;
    o.runs = 4;
    o.overrides = ov;
    o.out = a.string();
    o.jobs = 1;
    const sim::BatchOutcome oa = sim::runBatch(s, o);
    o.out = b.string();
    o.jobs = 2;
    sim::runBatch(s, o);
    for (const char* f : {"anees.csv", "mc_summary.json", "runs/run_0000/metrics.csv", "runs/run_0003/metrics.csv"}) {
      INFO(f);
      CHECK(slambot_test::slurp(a / f) == slambot_test::slurp(b / f));
    }
    const nlohmann::json& j = oa.summary;
    CHECK(j["completed"] == 4);
    CHECK(j["anees"]["pose"]["dof"] == 3);
    CHECK(j["anees"]["position"]["dof"] == 2);
    CHECK(j["anees"]["orientation"]["dof"] == 1);
    CHECK(j["anees"]["landmark"]["dof"] == 2);
    CHECK(j["anees"]["pose"]["frames_scored"] == 59);
    CHECK(j["anees"]["landmark"]["values"].get<long long>() > 0);
    fs::remove_all(a);
    fs::remove_all(b);
  }
}

TEST_CASE("slambot observe on huang_circles: the standard EKF's linearisation has 2 unobservable directions, "
          "ideal/FEJ/OC/robocentric 3", "[planar][scenario][observability]") {
  // Seed 1, run 0, two windows of 260 scans from t = 300 s (each about one loop, every landmark
  // in the state). Measured (standard): 3rd smallest singular value 9.3e-5 and 1.2e-4 of the
  // largest; the exact null directions of the others <= 1e-15.
  sim::PlanarObserveOptions o;
  o.from = 300;
  o.window = 260;
  for (const char* type : {"ekf_slam", "ideal_ekf", "fej_ekf", "oc_ekf"}) {
    INFO(type);
    const sim::Scenario s = loadFile(kHuang, {"duration=830", std::string("estimator.type=") + type});
    const sim::PlanarObserveResult r = sim::observePlanar(s, o);
    REQUIRE(r.windows.size() == 2u);
    for (const sim::PlanarObserveWindow& w : r.windows) {
      CHECK(w.columns == 43);
      CHECK(w.unobservable == (std::string(type) == "ekf_slam" ? 2 : 3));
    }
  }
  // The robocentric filter: O's x_W^R columns are zero (no observation involves the world frame
  // and no landmark's motion does), so its three null directions are exact and are the true
  // system's; the landmark columns are full rank.
  {
    const sim::Scenario s = loadFile(kHuang, {"duration=830", "estimator.type=robocentric_ekf"});
    const sim::PlanarObserveResult r = sim::observePlanar(s, o);
    REQUIRE(r.windows.size() == 2u);
    for (const sim::PlanarObserveWindow& w : r.windows) {
      INFO("4th smallest over the largest: " << w.smallest(0) << "; 3rd: " << w.smallest(1));
      CHECK(w.columns == 43);
      CHECK(w.unobservable == 3);
      CHECK(w.smallest(1) == 0.0);
      CHECK(w.smallest(0) > 1e-6);
    }
  }
  const sim::Scenario fs_ = loadFile(kHuang, {"estimator.type=fastslam"});
  CHECK_THROWS_WITH(sim::observePlanar(fs_, o), Catch::Contains("linearises no joint system"));
}

TEST_CASE("planar scenario mistakes are refused with the place named", "[planar][scenario][unit]") {
  CHECK(errorsOf(kHuang, {"robot.course=huang"}).find("robot.course: expected one of huang_circle, bailey_loop") !=
        std::string::npos);
  CHECK(errorsOf(kHuang, {"robot.sigma_range=-1"}).find("robot.sigma_range") != std::string::npos);
  CHECK(errorsOf(kHuang, {"robot.wheelbase=2"}).find("robot.wheelbase: key 'wheelbase' is not used by course 'huang_circle'") !=
        std::string::npos);
  CHECK(errorsOf(kHuang, {"robot.landmark_spread=9"}).find("robot.landmark_spread: expected in [landmark_clearance") !=
        std::string::npos);
  CHECK(errorsOf(kHuang, {"robot.max_range=0.4"}).find("robot.max_range: expected above min_range") != std::string::npos);
  CHECK(errorsOf(kBailey, {"robot.sigma_turn_rate_deg=1"}).find("not used by course 'bailey_loop'") != std::string::npos);
  CHECK(errorsOf(kHuang, {"estimator.type=monoslam"}).find("estimator.type: 'monoslam' needs a camera") != std::string::npos);
  CHECK(errorsOf(kHuang, {"estimator.fastslam.particles=0"}).find("estimator.fastslam.particles") != std::string::npos);
  CHECK(errorsOf(kHuang, {"estimator.fastslam.particle=10"}).find("unknown key 'particle'") != std::string::npos);
  CHECK(errorsOf(kHuang, {"duration=0.5"}).find("duration: expected at least one scan interval") != std::string::npos);
  CHECK(errorsOf(kHuang, {"camera={frame_rate: 10}"}).find("camera: not used by a planar robot scenario") !=
        std::string::npos);
  // A planar filter on a camera scenario.
  const std::string room = std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_static.yaml";
  CHECK(errorsOf(room, {"estimator.type=fej_ekf"}).find("estimator.type: 'fej_ekf' is a planar robot's filter") !=
        std::string::npos);
  // The file's values in SI units.
  const sim::Scenario s = loadFile(kBailey);
  REQUIRE(s.planar);
  CHECK(s.planar->bailey.sigma_steer == Approx(3.0 * M_PI / 180.0));
  CHECK(s.planar->bailey.max_steer == Approx(M_PI / 6.0));
  CHECK(s.frameCount() == 1098);  // the loop's scans, fewer than the duration's
  const sim::Scenario h = loadFile(kHuang);
  CHECK(h.planar->huang.w == Approx(0.025));
  CHECK(h.frameCount() == 2501);
  CHECK(h.estimator.fastslam.particles == 300);
}

TEST_CASE("huang_circles, 50 runs x 2500 steps through the scenario file, seeds 1 and 3: the ideal EKF in band",
          "[planar][scenario][slow]") {
  // The CLI-level path (scenario file -> PlanarRun -> factory -> run loop -> scorer -> batch
  // aggregate). Measured: seed 1 in band 0.982 of the 2499 scored steps, seed 3 0.971
  // (docs/planar-slam.md, section 15); the bound 0.9 is the issue's.
  for (const char* seed : {"1", "3"}) {
    INFO("seed " << seed);
    const std::vector<std::string> ov = {"estimator.type=ideal_ekf", std::string("seed=") + seed};
    const sim::Scenario s = loadFile(kHuang, ov);
    const fs::path d = scratch(std::string("slow_ideal_") + seed);
    sim::BatchOptions o;
    o.runs = 50;
    o.jobs = 2;
    o.overrides = ov;
    o.out = d.string();
    const sim::BatchOutcome out = sim::runBatch(s, o);
    const nlohmann::json& p = out.summary["anees"]["pose"];
    CHECK(p["frames_scored"] == 2499);
    CHECK(p["fraction_inside"].get<double>() >= 0.9);
    fs::remove_all(d);
  }
}
