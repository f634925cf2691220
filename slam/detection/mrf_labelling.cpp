#include "slam/detection/mrf_labelling.hpp"

#include <algorithm>
// GCC 12 flags the boost::optional inside Boost 1.74's edge iterator as maybe uninitialised
// (inside Boost, at every instantiation); the warning is silenced for this file only.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <cassert>
#include <stdexcept>
#include <string>

namespace slam::detection {

DataTerm dataTerm(const BackgroundCosts& costs, const MrfOptions& options) {
  DataTerm d;
  dataTerm(costs, options, &d);
  return d;
}

void dataTerm(const BackgroundCosts& costs, const MrfOptions& options, DataTerm* out) {
  DataTerm& d = *out;
  d.width = costs.width;
  d.height = costs.height;
  d.background.resize(costs.background.size());
  d.foreground.assign(costs.background.size(), static_cast<double>(costs.foreground));
  for (std::size_t p = 0; p < costs.background.size(); ++p)
    d.background[p] = std::min(static_cast<double>(costs.background[p]), options.max_background_cost);
}

double labellingEnergy(const DataTerm& data, const LabelImage& labels, const MrfOptions& options) {
  assert(labels.width == data.width && labels.height == data.height);
  double unary = 0.0;
  long discontinuities = 0;
  const int w = data.width, h = data.height;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t p = static_cast<std::size_t>(r) * w + c;
      unary += labels.labels[p] ? data.foreground[p] : data.background[p];
      if (c + 1 < w) discontinuities += labels.labels[p] != labels.labels[p + 1];
      if (r + 1 < h) discontinuities += labels.labels[p] != labels.labels[p + w];
    }
  return unary + options.smoothness * static_cast<double>(discontinuities);
}

LabelImage labelPerPixel(const DataTerm& data) {
  LabelImage l(data.width, data.height);
  for (std::size_t p = 0; p < data.pixels(); ++p) l.labels[p] = data.foreground[p] < data.background[p] ? 1 : 0;
  return l;
}

LabelImage labelIcm(const DataTerm& data, const MrfOptions& options, IcmReport* report) {
  LabelImage l = labelPerPixel(data);
  const int w = data.width, h = data.height;
  const double beta = options.smoothness;
  // A pixel's decision depends only on its data term and its four neighbours, and a tie keeps
  // the label, so a pixel none of whose neighbours changed since its last visit would decide
  // the same again: each sweep visits only the pixels marked active, which gives the labelling
  // of full raster sweeps (checked against them in tests/slam/test_mrf_labelling.cpp) at a
  // fraction of the cost once few labels move.
  std::vector<std::uint8_t> active(l.pixels(), 1), next(l.pixels(), 0);
  IcmReport rep;
  while (rep.sweeps < options.icm_max_sweeps) {
    ++rep.sweeps;
    int changed = 0;
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * w + c;
        if (!active[p]) continue;
        active[p] = 0;
        int fg_neighbours = 0, neighbours = 0;
        if (c > 0) ++neighbours, fg_neighbours += l.labels[p - 1];
        if (c + 1 < w) ++neighbours, fg_neighbours += l.labels[p + 1];
        if (r > 0) ++neighbours, fg_neighbours += l.labels[p - w];
        if (r + 1 < h) ++neighbours, fg_neighbours += l.labels[p + w];
        // Local energy of each label: its data cost and beta per neighbour that disagrees.
        const double e_bg = data.background[p] + beta * fg_neighbours;
        const double e_fg = data.foreground[p] + beta * (neighbours - fg_neighbours);
        const std::uint8_t best = e_fg < e_bg ? 1 : e_bg < e_fg ? 0 : l.labels[p];
        if (best == l.labels[p]) continue;
        l.labels[p] = best;
        ++changed;
        // Neighbours after p in raster order are revisited in this sweep, those before in the next.
        if (c > 0) next[p - 1] = 1;
        if (r > 0) next[p - w] = 1;
        if (c + 1 < w) active[p + 1] = 1;
        if (r + 1 < h) active[p + w] = 1;
      }
    rep.changed += changed;
    if (changed == 0) break;
    active.swap(next);
  }
  if (report) *report = rep;
  return l;
}

// ---------------------------------------------------------------------------------------------
// Graph cut. Pixels are the vertices 0 .. n-1, then the source (background) and the sink
// (foreground). A pixel on the source side is background and the cut pays its edge to the sink,
// so cap(p -> t) = D_p(0) and cap(s -> p) = D_p(1), each less their minimum (a constant of E);
// two neighbours on different sides pay beta on the edge between them.

namespace {
using Traits = boost::adjacency_list_traits<boost::vecS, boost::vecS, boost::directedS>;
struct VertexData {
  boost::default_color_type color = boost::white_color;
  long distance = 0;
  Traits::edge_descriptor predecessor;
};
struct EdgeData {
  double capacity = 0.0;
  double residual = 0.0;
  Traits::edge_descriptor reverse;
};
using BkGraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS, VertexData, EdgeData>;
}  // namespace

struct GraphCutLabeller::Graph {
  int width = 0, height = 0;
  BkGraph g;
  Traits::vertex_descriptor source{}, sink{};
  std::vector<Traits::edge_descriptor> from_source, to_sink;  // per pixel
  std::vector<std::pair<Traits::edge_descriptor, Traits::edge_descriptor>> pairs;  // both directions

  std::pair<Traits::edge_descriptor, Traits::edge_descriptor> addPair(Traits::vertex_descriptor a,
                                                                      Traits::vertex_descriptor b) {
    const auto ab = boost::add_edge(a, b, g).first;
    const auto ba = boost::add_edge(b, a, g).first;
    g[ab].reverse = ba;
    g[ba].reverse = ab;
    return {ab, ba};
  }

  void build(int w, int h) {
    width = w;
    height = h;
    const std::size_t n = static_cast<std::size_t>(w) * h;
    g = BkGraph(n + 2);
    source = n;
    sink = n + 1;
    from_source.resize(n);
    to_sink.resize(n);
    pairs.clear();
    for (std::size_t p = 0; p < n; ++p) {
      from_source[p] = addPair(source, p).first;
      to_sink[p] = addPair(p, sink).first;
    }
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        const std::size_t p = static_cast<std::size_t>(r) * w + c;
        if (c + 1 < w) pairs.push_back(addPair(p, p + 1));
        if (r + 1 < h) pairs.push_back(addPair(p, p + w));
      }
  }
};

GraphCutLabeller::GraphCutLabeller() : g_(std::make_unique<Graph>()) {}
GraphCutLabeller::~GraphCutLabeller() = default;

LabelImage GraphCutLabeller::solve(const DataTerm& data, const MrfOptions& options) {
  if (!(options.smoothness >= 0.0))
    throw std::invalid_argument("MrfOptions::smoothness: expected >= 0, found " + std::to_string(options.smoothness));
  Graph& G = *g_;
  if (G.width != data.width || G.height != data.height || G.from_source.size() != data.pixels())
    G.build(data.width, data.height);
  BkGraph& g = G.g;
  // Every edge's capacity is set: the terminal links from the data term, the reverse edges 0.
  for (std::size_t p = 0; p < data.pixels(); ++p) {
    const double m = std::min(data.background[p], data.foreground[p]);
    const auto es = G.from_source[p], et = G.to_sink[p];
    g[es].capacity = data.foreground[p] - m;
    g[g[es].reverse].capacity = 0.0;
    g[et].capacity = data.background[p] - m;
    g[g[et].reverse].capacity = 0.0;
  }
  for (const auto& [ab, ba] : G.pairs) g[ab].capacity = g[ba].capacity = options.smoothness;
  // Boost's solver starts every residual from the capacity and resets colours and distances.
  last_flow_ = boost::boykov_kolmogorov_max_flow(
      g, boost::get(&EdgeData::capacity, g), boost::get(&EdgeData::residual, g), boost::get(&EdgeData::reverse, g),
      boost::get(&VertexData::predecessor, g), boost::get(&VertexData::color, g), boost::get(&VertexData::distance, g),
      boost::get(boost::vertex_index, g), G.source, G.sink);
  // The source tree (the vertices the source still reaches in the residual graph) is background.
  const boost::default_color_type source_colour = g[G.source].color;
  LabelImage l(data.width, data.height);
  for (std::size_t p = 0; p < data.pixels(); ++p) l.labels[p] = g[p].color == source_colour ? 0 : 1;
  return l;
}

}  // namespace slam::detection
