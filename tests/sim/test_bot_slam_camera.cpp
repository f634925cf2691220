// Trackers riding on the SLAM camera (MonoSLAMBOT's oracle): what the ego-motion covariance
// does to their consistency, on walkers that move at exactly constant velocity (so that the
// target model is right and only the camera's part is tested), and the IMM of
// scenarios/room_walkers.yaml against the manoeuvring walkers. Figures and the experiments
// behind them: docs/bot.md, section 17.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "sim/estimation_run.hpp"
#include "sim/scenario_loader.hpp"
#include "sim/scoring/consistency.hpp"

namespace {

sim::Scenario load(const std::vector<std::string>& overrides) {
  const sim::LoadResult lr =
      sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml", overrides);
  for (const auto& e : lr.errors) FAIL(sim::formatDiagnostic(e));
  REQUIRE(lr.scenario);
  return *lr.scenario;
}

struct TrackerStats {
  long long values = 0;
  double sum = 0.0;
  long long above_99 = 0;  // NEES above the chi-square(6) 99% quantile, 16.81
  double mean() const { return sum / static_cast<double>(values); }
  double shareAbove() const { return static_cast<double>(above_99) / static_cast<double>(values); }
};

// Every scored tracker-frame from each tracker's 10th frame on, over runs 0..runs-1.
TrackerStats trackerStats(const sim::Scenario& s, int runs) {
  TrackerStats st;
  for (int run = 0; run < runs; ++run) {
    sim::RunOptions ro;
    ro.run = static_cast<std::uint64_t>(run);
    ro.record_trackers = true;
    const sim::RunResult r = sim::runEstimator(s, ro);
    REQUIRE_FALSE(r.diverged);
    REQUIRE(r.trackers_recorded);
    std::map<int, int> first;
    for (const sim::TrackerRecord& t : r.tracker_records) {
      const int f0 = first.emplace(t.id, t.frame).first->second;
      if (t.frame - f0 < 10 || !std::isfinite(t.nees)) continue;
      ++st.values;
      st.sum += t.nees;
      st.above_99 += t.nees > 16.81 ? 1 : 0;
    }
  }
  return st;
}

}  // namespace

TEST_CASE("trackers on the SLAM camera: the ego-motion covariance from pose clones, not from the rates alone",
          "[bot][scenario]") {
  // room_walkers cut to 10 s, 4 runs (scenario seed 7), the oracle's labels, every walker at
  // a constant 0.15-0.16 m/s and the single constant-velocity model (sigma_acc 0.1): the target
  // model holds, so what is left is the camera. Measured: ego-motion covariance from the
  // joint covariance of two pose clones, mean NEES 3.11 and 0.000 of the values above the
  // 99% quantile (18713 values); from the previous frame's rates alone (the first version),
  // 8.02 and 0.151. On the known camera the same runs are at 2.5 (20 s, 10 runs).
  sim::Scenario s = load({"duration=10", "estimator.type=oracle", "world.objects[0].behaviour.velocity=[0.15,0]",
                          "world.objects[1].behaviour={type: constant_velocity, velocity: [-0.15,0]}",
                          "world.objects[2].behaviour={type: constant_velocity, velocity: [-0.15,0.05]}"});
  s.estimator.trackers.bank.bot.modes.clear();
  s.estimator.trackers.bank.bot.sigma_acc = 0.1;
  using C = slam::MonoSlamBotOptions::EgoMotionCovariance;
  REQUIRE(s.estimator.monoslambot.ego_motion_covariance == C::PoseClones);
  const TrackerStats clones = trackerStats(s, 4);
  s.estimator.monoslambot.ego_motion_covariance = C::Rates;
  const TrackerStats rates = trackerStats(s, 4);
  INFO("pose clones: mean " << clones.mean() << ", above 16.81: " << clones.shareAbove() << " of " << clones.values);
  INFO("rates: mean " << rates.mean() << ", above 16.81: " << rates.shareAbove() << " of " << rates.values);
  REQUIRE(clones.values > 10000);
  CHECK(clones.mean() < 5.0);
  CHECK(clones.shareAbove() < 0.01);
  CHECK(rates.shareAbove() > 0.08);
}

namespace {

// Frames-in-band of the trackers' NEES over 20 runs, from each tracker's 10th frame on, two ways
// (docs/bot.md, section 17.6):
// - pooled: every tracker of every run at a frame, against chi2(6 N)/N for its N values (the
//   statistic of `slambot mc`). The ~11 trackers of a walker seen in a frame share its motion
//   and the camera's error (measured intra-class correlation 0.20-0.81), so the values are not
//   independent and the band is too narrow for their mean: its size is unknown.
// - one per run: per frame, the oldest tracker of age >= 10 of each run (ties: lowest id),
//   chosen without looking at its error. The runs are independent, so for a consistent filter
//   the frame's mean is chi2(6 N)/N, N the runs with such a tracker: each frame's test has size
//   5%, and with the measured autocorrelation (lag 1: 0.37-0.98) a consistent filter's fraction
//   in band has its 1% quantile at 0.80-0.93 (simulated, tools/analysis/bot_band_stats.py): the
//   bar of 0.8 fails such a filter in at most about 1.5% of batches. (An IMM's NEES is not
//   chi-square even when the IMM is right; docs/bot.md, section 17.6, measures what that costs.)
struct BandFractions {
  double pooled = 0.0;
  double one_per_run = 0.0;
  std::size_t frames = 0;
};

BandFractions bandFractions(const sim::Scenario& s) {
  std::map<int, std::pair<double, long long>> pooled;  // frame -> (sum, values)
  std::map<int, std::pair<double, long long>> one;
  for (int run = 0; run < 20; ++run) {
    sim::RunOptions ro;
    ro.run = static_cast<std::uint64_t>(run);
    ro.record_trackers = true;
    const sim::RunResult r = sim::runEstimator(s, ro);
    REQUIRE(r.trackers_recorded);
    std::map<int, int> first;
    std::map<int, std::tuple<int, int, double>> oldest;  // frame -> (age, -id, nees)
    for (const sim::TrackerRecord& t : r.tracker_records) {
      const int f0 = first.emplace(t.id, t.frame).first->second;
      const int age = t.frame - f0;
      if (age < 10 || !std::isfinite(t.nees)) continue;
      auto& pf = pooled[t.frame];
      pf.first += t.nees;
      ++pf.second;
      const auto cand = std::make_tuple(age, -t.id, t.nees);
      auto it = oldest.find(t.frame);
      if (it == oldest.end() || std::make_pair(age, -t.id) > std::make_pair(std::get<0>(it->second), std::get<1>(it->second)))
        oldest[t.frame] = cand;
    }
    for (const auto& [frame, o] : oldest) {
      auto& pf = one[frame];
      pf.first += std::get<2>(o);
      ++pf.second;
    }
  }
  auto fraction = [](const std::map<int, std::pair<double, long long>>& per_frame) {
    int inside = 0;
    for (const auto& [frame, pf] : per_frame) {
      const sim::ChiSquareBand b = sim::aneesBand(6, static_cast<int>(pf.second), 0.95);
      const double m = pf.first / static_cast<double>(pf.second);
      inside += (m >= b.lower && m <= b.upper) ? 1 : 0;
    }
    return static_cast<double>(inside) / static_cast<double>(per_frame.size());
  };
  return {fraction(pooled), fraction(one), one.size()};
}

}  // namespace

TEST_CASE("room_walkers with MonoSLAMBOT: trackers in their ANEES band for 80% of the frames (issue 17's bar)",
          "[bot][scenario][statistical][slow]") {
  // The bar: 20 runs of 20 s, at the scenario's seed 7 and at seed 8; per frame the
  // trackers' NEES from their 10th frame on inside the two-sided 95% band in at least 80% of
  // the frames. Asserted on the statistic of known size (one tracker per run); the pooled one
  // is printed beside it. NOT MET: one tracker per run 102 of 543 frames (0.188) at seed 7 and
  // 63 of 542 (0.116) at seed 8; pooled 0.094 and 0.024. Why, and what is left: docs/bot.md,
  // sections 17.6-17.7.
  for (std::uint64_t seed : {7u, 8u}) {
    sim::Scenario s = load({"estimator.type=monoslambot"});
    s.seed = seed;
    const BandFractions f = bandFractions(s);
    INFO("seed " << seed << ", " << f.frames << " frames: one tracker per run " << f.one_per_run
                 << " of the frames in band, pooled " << f.pooled);
    CHECK(f.one_per_run >= 0.8);
  }
}

TEST_CASE("estimator.trackers.modes: at least two, and not beside sigma_acc", "[bot][unit]") {
  auto errors = [](const std::vector<std::string>& o) {
    const sim::LoadResult lr =
        sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml", o);
    std::string all;
    for (const auto& e : lr.errors) all += sim::formatDiagnostic(e) + "\n";
    return all;
  };
  CHECK(errors({}).empty());
  CHECK(errors({"estimator.trackers.modes=[{sigma_acc: 0.1, sigma_acc_vertical: 0.1, sojourn_s: 3}]"})
            .find("estimator.trackers.modes: expected at least 2 motion modes") != std::string::npos);
  CHECK(errors({"estimator.trackers.sigma_acc=0.5"}).find("give either 'modes' or 'sigma_acc'") != std::string::npos);
  CHECK(errors({"estimator.trackers.modes=[{sigma_acc: 0.1, sigma_acc_vertical: 0.1, sojourn_s: 3}, "
                "{sigma_acc: 3, sigma_acc_vertical: 3, sojourn_s: 0}]"})
            .find("estimator.trackers.modes[1].sojourn_s") != std::string::npos);
  const sim::LoadResult ok = sim::loadScenarioFile(std::string(SLAMBOT_SOURCE_DIR) + "/scenarios/room_walkers.yaml", {});
  REQUIRE(ok.scenario);
  REQUIRE(ok.scenario->estimator.trackers.bank.bot.modes.size() == 2);
  CHECK(ok.scenario->estimator.trackers.bank.bot.modes[1].sigma_acc == 3.0);
  CHECK(ok.scenario->estimator.trackers.bank.bot.modes[1].sojourn == 3.0);
}
