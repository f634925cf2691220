// MAP-MRF labelling: the graph cut's energy equals the brute-force minimum over every labelling
// of small images (3x4: 4096 labellings, 4x4: 65536), ICM's is never below it, and with beta = 0
// both return the per-pixel decision.
#include <catch2/catch.hpp>
#include <limits>
#include <utility>

#include "slam/detection/mrf_labelling.hpp"
#include "slam/util/rng.hpp"

using namespace slam::detection;

namespace {

DataTerm randomTerm(int w, int h, slam::Rng& rng) {
  DataTerm d;
  d.width = w;
  d.height = h;
  for (int p = 0; p < w * h; ++p) {
    d.background.push_back(rng.uniform(0.0, 10.0));
    d.foreground.push_back(rng.uniform(0.0, 10.0));
  }
  return d;
}

double bruteForceMinimum(const DataTerm& d, const MrfOptions& o) {
  const int n = d.width * d.height;
  double best = std::numeric_limits<double>::infinity();
  LabelImage l(d.width, d.height);
  for (long bits = 0; bits < (1L << n); ++bits) {
    for (int p = 0; p < n; ++p) l.labels[p] = (bits >> p) & 1;
    best = std::min(best, labellingEnergy(d, l, o));
  }
  return best;
}

// ICM with full raster sweeps, the plain form of the algorithm.
LabelImage icmFullSweeps(const DataTerm& d, const MrfOptions& o, int* sweeps) {
  LabelImage l = labelPerPixel(d);
  const int w = d.width, h = d.height;
  for (*sweeps = 1; *sweeps <= o.icm_max_sweeps; ++*sweeps) {
    int changed = 0;
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const int p = r * w + c;
        int fg = 0, n = 0;
        for (const auto& [dr, dc] : {std::pair{0, -1}, std::pair{0, 1}, std::pair{-1, 0}, std::pair{1, 0}})
          if (r + dr >= 0 && r + dr < h && c + dc >= 0 && c + dc < w) ++n, fg += l.labels[(r + dr) * w + c + dc];
        const double e0 = d.background[p] + o.smoothness * fg, e1 = d.foreground[p] + o.smoothness * (n - fg);
        const std::uint8_t best = e1 < e0 ? 1 : e0 < e1 ? 0 : l.labels[p];
        changed += best != l.labels[p];
        l.labels[p] = best;
      }
    if (changed == 0) break;
  }
  *sweeps = std::min(*sweeps, o.icm_max_sweeps);
  return l;
}

}  // namespace

TEST_CASE("ICM with its active-pixel list equals ICM with full sweeps", "[unit][detection]") {
  slam::Rng rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    DataTerm d = randomTerm(37, 23, rng);
    MrfOptions o;
    o.smoothness = rng.uniform(0.5, 6.0);
    o.icm_max_sweeps = trial % 4 == 0 ? 2 : 50;
    IcmReport rep;
    int sweeps = 0;
    const LabelImage fast = labelIcm(d, o, &rep);
    CHECK(fast.labels == icmFullSweeps(d, o, &sweeps).labels);
    CHECK(rep.sweeps == sweeps);
  }
}

TEST_CASE("graph cut reaches the brute-force minimum of small Potts energies, ICM does not go below", "[unit][detection]") {
  slam::Rng rng(20261222);
  GraphCutLabeller cut;  // one labeller for every size: its graph is rebuilt or reused
  int icm_above = 0, cases = 0;
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{3, 4}, {4, 4}, {4, 3}, {3, 4}}) {
    for (const double beta : {0.0, 0.5, 2.0, 5.0, 20.0}) {
      for (int trial = 0; trial < 5; ++trial) {
        const DataTerm d = randomTerm(w, h, rng);
        MrfOptions o;
        o.smoothness = beta;
        const double e_min = bruteForceMinimum(d, o);
        const LabelImage gc = cut.solve(d, o);
        const double e_gc = labellingEnergy(d, gc, o);
        IcmReport rep;
        const double e_icm = labellingEnergy(d, labelIcm(d, o, &rep), o);
        INFO(w << "x" << h << " beta " << beta << " trial " << trial << ": brute " << e_min << " cut " << e_gc << " icm "
               << e_icm);
        CHECK(e_gc == Approx(e_min).epsilon(1e-12).margin(1e-9));
        // The flow is the minimum less the constant sum_p min(D_p(0), D_p(1)).
        double constant = 0.0;
        for (std::size_t p = 0; p < d.pixels(); ++p) constant += std::min(d.background[p], d.foreground[p]);
        CHECK(cut.lastFlow() + constant == Approx(e_min).margin(1e-9));
        CHECK(e_icm >= e_min - 1e-9);
        CHECK(e_icm <= labellingEnergy(d, labelPerPixel(d), o) + 1e-9);  // ICM only lowers E
        if (beta == 0.0) {
          CHECK(gc.labels == labelPerPixel(d).labels);
          CHECK(rep.changed == 0);
        }
        icm_above += e_icm > e_min + 1e-9;
        ++cases;
      }
    }
  }
  // The cases are hard enough that the local method misses the optimum in some of them.
  INFO("ICM above the minimum in " << icm_above << " of " << cases << " cases");
  CHECK(icm_above > 0);
}

TEST_CASE("graph cut and ICM remove an isolated foreground pixel and keep a block", "[unit][detection]") {
  DataTerm d;
  d.width = 10;
  d.height = 8;
  d.background.assign(80, 0.0);
  d.foreground.assign(80, 8.0);
  auto setFg = [&](int r, int c) {
    d.background[r * 10 + c] = 16.0;
    d.foreground[r * 10 + c] = 8.0;
  };
  setFg(1, 1);  // lone pixel: 8 saved, 4 x beta = 12 paid at beta 3
  for (int r = 3; r < 7; ++r)
    for (int c = 4; c < 9; ++c) setFg(r, c);
  MrfOptions o;
  o.smoothness = 3.0;
  GraphCutLabeller cut;
  for (const LabelImage& l : {cut.solve(d, o), labelIcm(d, o)}) {
    CHECK(l.labels[1 * 10 + 1] == 0);
    int block = 0;
    for (int r = 3; r < 7; ++r)
      for (int c = 4; c < 9; ++c) block += l.labels[r * 10 + c];
    CHECK(block == 20);
  }
}
