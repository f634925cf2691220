// Objects and their tracks: the assignment against brute force, connected components, and the
// Kalman tracker's NEES on synthetic object motion drawn from its own model; birth, death and
// identities of two objects that cross.
#include <Eigen/Cholesky>
#include <catch2/catch.hpp>
#include <limits>
#include <map>

#include "slam/detection/assignment.hpp"
#include "slam/detection/connected_objects.hpp"
#include "slam/detection/object_tracker.hpp"
#include "slam/util/chi_square.hpp"
#include "slam/util/rng.hpp"

using namespace slam::detection;

namespace {

// Most allowed pairs first, then least cost, by trying every partial matching.
void bruteForce(const std::vector<double>& cost, const std::vector<bool>& allowed, int rows, int cols, int r,
                std::vector<bool>& used, int count, double sum, int* best_count, double* best_sum) {
  if (r == rows) {
    if (count > *best_count || (count == *best_count && sum < *best_sum - 1e-12)) *best_count = count, *best_sum = sum;
    return;
  }
  bruteForce(cost, allowed, rows, cols, r + 1, used, count, sum, best_count, best_sum);  // row r unassigned
  for (int c = 0; c < cols; ++c)
    if (!used[c] && allowed[r * cols + c]) {
      used[c] = true;
      bruteForce(cost, allowed, rows, cols, r + 1, used, count + 1, sum + cost[r * cols + c], best_count, best_sum);
      used[c] = false;
    }
}

}  // namespace

TEST_CASE("assignment: most allowed pairs at least cost, as brute force finds", "[unit][detection]") {
  slam::Rng rng(15);
  for (int trial = 0; trial < 300; ++trial) {
    const int rows = 1 + static_cast<int>(rng.uniformInt(6)), cols = 1 + static_cast<int>(rng.uniformInt(6));
    const double p_allowed = trial % 3 == 0 ? 1.0 : rng.uniform(0.2, 0.9);
    std::vector<double> cost(rows * cols);
    std::vector<bool> allowed(rows * cols);
    for (int k = 0; k < rows * cols; ++k) {
      cost[k] = trial % 5 == 0 ? std::floor(rng.uniform(-3.0, 4.0)) : rng.uniform(-5.0, 10.0);  // ties, negatives
      allowed[k] = rng.bernoulli(p_allowed);
    }
    const std::vector<int> m = assignMinCost(cost, rows, cols, allowed);
    int count = 0;
    double sum = 0.0;
    std::vector<bool> col_used(cols, false);
    for (int r = 0; r < rows; ++r) {
      if (m[r] < 0) continue;
      REQUIRE(m[r] < cols);
      REQUIRE(allowed[r * cols + m[r]]);
      REQUIRE_FALSE(col_used[m[r]]);
      col_used[m[r]] = true;
      ++count;
      sum += cost[r * cols + m[r]];
    }
    int best_count = -1;
    double best_sum = std::numeric_limits<double>::infinity();
    std::vector<bool> used(cols, false);
    bruteForce(cost, allowed, rows, cols, 0, used, 0, 0.0, &best_count, &best_sum);
    INFO("trial " << trial << " " << rows << "x" << cols);
    CHECK(count == best_count);
    CHECK(sum == Approx(best_sum).margin(1e-9));
  }
  CHECK(assignMinCost({}, 0, 3).empty());
  CHECK(assignMinCost({1.0, 2.0}, 2, 1) == std::vector<int>{0, -1});
}

TEST_CASE("connected objects: 8- and 4-connectivity, area filter, boxes and centroids", "[unit][detection]") {
  LabelImage m(8, 6);
  auto set = [&](int r, int c) { m.labels[r * 8 + c] = 1; };
  set(0, 0), set(1, 1);                     // diagonal pair: one object with 8-connectivity, two with 4
  for (int r = 2; r < 5; ++r)
    for (int c = 4; c < 7; ++c) set(r, c);  // 3x3 block
  set(5, 0);                                // single pixel
  ObjectOptions o;
  o.min_area_px = 1;
  auto objs = connectedObjects(m, o);
  REQUIRE(objs.size() == 3);
  CHECK(objs[0].area_px == 2);
  CHECK(objs[0].box.w == 2);
  CHECK(objs[0].box.h == 2);
  CHECK(objs[1].area_px == 9);
  CHECK(objs[1].box.x == 4);
  CHECK(objs[1].box.y == 2);
  CHECK(objs[1].u == Approx(5.5));
  CHECK(objs[1].v == Approx(3.5));
  o.eight_connected = false;
  CHECK(connectedObjects(m, o).size() == 4);
  o.min_area_px = 2;
  CHECK(connectedObjects(m, o).size() == 1);  // 4-connected: only the block has 2 or more pixels
}

TEST_CASE("object tracker: NEES of a constant-velocity object drawn from the model is chi-square", "[statistical][detection]") {
  // 200 runs of 60 frames at seed 7: truth and measurements drawn from the filter's own model,
  // the prior drawn around the first measurement as the tracker initialises. The mean NEES over
  // the runs at each frame is tested against the two-sided 95 % band of chi-square(4 N) / N.
  // The gate is widened to chi-square 30 (2 dof: 3e-7 of the true detections outside) so that
  // no run loses its track to a gated-out detection, which would select the runs scored.
  TrackerOptions opt;
  opt.gate_chi2 = 30.0;
  const int runs = 200, frames = 60;
  slam::Rng rng(7);
  std::vector<double> nees_sum(frames, 0.0);
  std::vector<int> nees_n(frames, 0);
  const Eigen::Matrix4d F = ObjectTracker::transition(opt.frame_dt);
  for (int run = 0; run < runs; ++run) {
    ObjectTracker tracker(opt);
    const Eigen::Matrix4d Lq = Eigen::LLT<Eigen::Matrix4d>(tracker.processNoise(opt.frame_dt)).matrixL();
    Eigen::Vector4d x(300.0, 200.0, rng.normal(0.0, opt.initial_speed_sd), rng.normal(0.0, opt.initial_speed_sd));
    for (int f = 0; f < frames; ++f) {
      if (f > 0) x = F * x + Lq * Eigen::Vector4d(rng.normal(), rng.normal(), rng.normal(), rng.normal());
      const double u = x(0) + rng.normal(0.0, opt.measurement_sd), v = x(1) + rng.normal(0.0, opt.measurement_sd);
      tracker.step({Box{u - 10.0, v - 20.0, 20.0, 40.0}});
      for (const Track& t : tracker.tracks())
        if (t.id == 1) {
          const Eigen::Vector4d e = x - t.x;
          nees_sum[f] += e.dot(t.P.llt().solve(e));
          ++nees_n[f];
        }
    }
  }
  int in_band = 0, scored = 0;
  double total = 0.0;
  for (int f = 0; f < frames; ++f) {
    REQUIRE(nees_n[f] == runs);  // track 1 lives on in every run
    const int n = nees_n[f];
    const double mean = nees_sum[f] / n;
    const double lo = slam::chiSquareQuantile(0.025, 4 * n) / n, hi = slam::chiSquareQuantile(0.975, 4 * n) / n;
    in_band += mean >= lo && mean <= hi;
    ++scored;
    total += mean;
  }
  INFO("frames in band " << in_band << " of " << scored << ", mean NEES " << total / scored);
  CHECK(in_band >= 0.9 * scored);
  CHECK(total / scored == Approx(4.0).margin(0.15));
}

TEST_CASE("object tracker: two objects that cross keep their ids, birth, confirmation and death", "[unit][detection]") {
  TrackerOptions opt;
  opt.measurement_sd = 2.0;
  ObjectTracker tracker(opt);
  // A moves right at 100 px/s, B left at 100 px/s on nearly the same row; they cross at frame 10.
  std::map<int, int> id_of;  // 0 = A, 1 = B
  for (int f = 0; f < 20; ++f) {
    const double ua = 200.0 + 10.0 * f, ub = 400.0 - 10.0 * f;
    std::vector<Box> d{Box{ua - 10, 100 - 20, 20, 40}, Box{ub - 10, 104 - 20, 20, 40}};
    const std::vector<int> ids = tracker.step(d);
    if (f == 0) {
      id_of[0] = ids[0], id_of[1] = ids[1];
      CHECK(tracker.reported().empty());  // tentative
    }
    CHECK(ids[0] == id_of[0]);
    CHECK(ids[1] == id_of[1]);
    if (f >= opt.min_hits - 1) CHECK(tracker.reported().size() == 2);
  }
  // Both vanish: the tracks coast for max_misses frames, then die.
  for (int f = 0; f < opt.max_misses; ++f) {
    tracker.step({});
    CHECK(tracker.tracks().size() == 2);
    CHECK(tracker.reported().empty());
  }
  tracker.step({});
  CHECK(tracker.tracks().empty());
  // A lone detection is a tentative track that dies at its first miss.
  tracker.step({Box{0, 0, 10, 10}});
  CHECK(tracker.tracks().size() == 1);
  CHECK(tracker.tracks()[0].id == 3);
  tracker.step({});
  CHECK(tracker.tracks().empty());
}
