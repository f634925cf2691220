#pragma once
// MAP-MRF foreground/background labelling of an image: the labelling L minimising
//   E(L) = sum_p D_p(L_p) + beta * #{4-neighbour pairs (p, q) with L_p != L_q}
// (a binary Potts model). Exact by a minimum s-t cut (Boykov and Kolmogorov, PAMI 26(9), 2004;
// Boost.Graph's boykov_kolmogorov_max_flow; binary Potts energies are graph-representable,
// Kolmogorov and Zabih, PAMI 26(2), 2004), or approximately by iterated conditional modes
// (Besag, JRSS B 48(3), 1986), which only ever lowers E and stops in a local minimum.

#include <cstdint>
#include <memory>
#include <vector>

#include "slam/detection/background_gmm.hpp"
#include "slam/detection/image_u8.hpp"

namespace slam::detection {

struct MrfOptions {
  /// beta: the cost of one pair of 4-neighbours with different labels, in the data term's unit
  /// (negative log-likelihood); 0 returns the per-pixel decision. Typical 1 to 4.
  double smoothness = 2.0;
  /// The background cost of a pixel is capped here (a truncated data term, so that one
  /// outlying pixel cannot outweigh its neighbours without bound); >= the foreground cost keeps
  /// the per-pixel decisions of the GMM. Typical 2 x the foreground cost (0.5 Tb).
  double max_background_cost = 16.0;
  /// ICM: at most this many raster sweeps (it usually stops earlier, when a sweep changes nothing).
  int icm_max_sweeps = 10;
};

/// The unary term D_p(0) (background) and D_p(1) (foreground) of every pixel.
struct DataTerm {
  int width = 0;
  int height = 0;
  std::vector<double> background;  ///< D_p(0), row-major
  std::vector<double> foreground;  ///< D_p(1), row-major
  std::size_t pixels() const { return static_cast<std::size_t>(width) * height; }
};

/// D_p(0) = min(GMM background cost, max_background_cost), D_p(1) = the GMM's foreground cost.
DataTerm dataTerm(const BackgroundCosts& costs, const MrfOptions& options);
/// The same into `out`, reusing its storage (a video's frames are all the same size).
void dataTerm(const BackgroundCosts& costs, const MrfOptions& options, DataTerm* out);

/// E(L) for the data term and beta = options.smoothness.
double labellingEnergy(const DataTerm& data, const LabelImage& labels, const MrfOptions& options);

/// The per-pixel minimum of the data term (ties: background); the MRF with beta = 0.
LabelImage labelPerPixel(const DataTerm& data);

struct IcmReport {
  int sweeps = 0;   ///< sweeps run (the last changed nothing unless the limit was reached)
  int changed = 0;  ///< label changes over all sweeps
};

/// ICM from the per-pixel labelling: each pixel in raster order takes the label of least
/// local energy given its neighbours (ties keep the label), until a sweep changes nothing.
LabelImage labelIcm(const DataTerm& data, const MrfOptions& options, IcmReport* report = nullptr);

/// Exact minimiser by graph cut. Keeps its graph between calls of the same image size (only the
/// capacities change from frame to frame), so one labeller per video.
class GraphCutLabeller {
 public:
  GraphCutLabeller();
  ~GraphCutLabeller();
  GraphCutLabeller(const GraphCutLabeller&) = delete;
  GraphCutLabeller& operator=(const GraphCutLabeller&) = delete;

  /// A minimiser of E (among several, the one whose background set is the source side of the
  /// minimum cut found).
  LabelImage solve(const DataTerm& data, const MrfOptions& options);
  /// The max-flow value of the last solve: E(min) minus the constant sum_p min(D_p(0), D_p(1)).
  double lastFlow() const { return last_flow_; }

 private:
  struct Graph;
  std::unique_ptr<Graph> g_;
  double last_flow_ = 0.0;
};

}  // namespace slam::detection
