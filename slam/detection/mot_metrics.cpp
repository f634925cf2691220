#include "slam/detection/mot_metrics.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "slam/detection/assignment.hpp"

namespace slam::detection {

namespace {

const char* const kFieldNames[] = {"frame", "id", "x", "y", "width", "height", "conf"};

double parseNumber(const std::string& cell, const std::string& where, int field) {
  const char* s = cell.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  const char* tail = end ? end : s;
  const bool blank_tail = std::all_of(tail, s + cell.size(), [](char c) { return c == ' ' || c == '\t' || c == '\r'; });
  if (cell.empty() || end == s || !blank_tail || errno == ERANGE || !std::isfinite(v))
    throw std::invalid_argument(where + ": field " + std::to_string(field + 1) + " (" + kFieldNames[field] +
                                "): expected a number, found '" + cell + "'");
  return v;
}

int parseWhole(const std::string& cell, const std::string& where, int field) {
  const double v = parseNumber(cell, where, field);
  if (v != std::floor(v) || std::abs(v) > 1e9)
    throw std::invalid_argument(where + ": field " + std::to_string(field + 1) + " (" + kFieldNames[field] +
                                "): expected a whole number, found '" + cell + "'");
  return static_cast<int>(v);
}

// The optimal one-to-one matching of a and b with IoU >= threshold, least total (1 - IoU).
std::vector<int> matchBoxes(const std::vector<const MotRow*>& a, const std::vector<const MotRow*>& b, double threshold) {
  const int n = static_cast<int>(a.size()), m = static_cast<int>(b.size());
  std::vector<double> cost(static_cast<std::size_t>(n) * m);
  std::vector<bool> allowed(cost.size());
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double o = iou(a[i]->box, b[j]->box);
      cost[static_cast<std::size_t>(i) * m + j] = 1.0 - o;
      allowed[static_cast<std::size_t>(i) * m + j] = o >= threshold;
    }
  return assignMinCost(cost, n, m, allowed);
}

}  // namespace

std::vector<MotRow> parseMot(const std::string& text, const std::string& name) {
  std::vector<MotRow> rows;
  std::istringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = name + ":" + std::to_string(number);
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();
    if (cells.size() < 7)
      throw std::invalid_argument(where + ": expected at least 7 comma-separated fields (frame,id,x,y,w,h,conf,...), found " +
                                  std::to_string(cells.size()));
    MotRow r;
    r.frame = parseWhole(cells[0], where, 0);
    r.id = parseWhole(cells[1], where, 1);
    r.box.x = parseNumber(cells[2], where, 2);
    r.box.y = parseNumber(cells[3], where, 3);
    r.box.w = parseNumber(cells[4], where, 4);
    r.box.h = parseNumber(cells[5], where, 5);
    r.conf = parseNumber(cells[6], where, 6);
    if (r.frame < 1) throw std::invalid_argument(where + ": field 1 (frame): expected a frame number >= 1, found " + cells[0]);
    if (r.box.w < 0.0 || r.box.h < 0.0)
      throw std::invalid_argument(where + ": fields 5-6 (width, height): expected >= 0, found " + cells[4] + ", " + cells[5]);
    rows.push_back(r);
  }
  return rows;
}

std::vector<MotRow> readMotFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::invalid_argument(path + ": cannot open the file for reading");
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) throw std::invalid_argument(path + ": read error");
  return parseMot(s.str(), path);
}

std::string formatMotRow(const MotRow& r) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d,%d,%.2f,%.2f,%.2f,%.2f,%.4g,-1,-1,-1", r.frame, r.id, r.box.x, r.box.y, r.box.w,
                r.box.h, r.conf);
  return buf;
}

MotScores scoreMot(const std::vector<MotRow>& truth, const std::vector<MotRow>& hypotheses, const MotOptions& options) {
  const double thr = options.iou_threshold;
  std::map<int, std::pair<std::vector<const MotRow*>, std::vector<const MotRow*>>> frames;
  for (const MotRow& r : truth) frames[r.frame].first.push_back(&r);
  for (const MotRow& r : hypotheses) frames[r.frame].second.push_back(&r);

  MotScores s;
  std::map<int, int> last_match;                    // truth id -> hypothesis id of its last match
  std::map<std::pair<int, int>, long> overlap;      // (truth id, hypothesis id) -> frames with IoU >= thr
  std::set<int> truth_ids, hyp_ids;
  double iou_sum = 0.0;
  for (auto& [frame, fr] : frames) {
    ++s.frames;
    std::vector<const MotRow*> G, H = fr.second;
    // Ignore step: a hypothesis matched (in the optimal matching against every truth box of
    // the frame) to an ignored box leaves the scoring; then the ignored boxes do.
    bool any_ignored = false;
    for (const MotRow* g : fr.first) any_ignored |= g->conf == 0.0;
    if (any_ignored && options.drop_hypotheses_on_ignored && !H.empty()) {
      const std::vector<int> m = matchBoxes(H, fr.first, thr);
      std::vector<const MotRow*> kept;
      for (std::size_t j = 0; j < H.size(); ++j)
        if (m[j] >= 0 && fr.first[m[j]]->conf == 0.0)
          ++s.ignored_hypotheses;
        else
          kept.push_back(H[j]);
      H = kept;
    }
    for (const MotRow* g : fr.first)
      if (g->conf != 0.0) G.push_back(g);
    s.truths += static_cast<long>(G.size());
    s.hypotheses += static_cast<long>(H.size());
    for (const MotRow* g : G) truth_ids.insert(g->id);
    for (const MotRow* h : H) hyp_ids.insert(h->id);

    // Detection: the frame on its own.
    for (int j : matchBoxes(G, H, thr)) s.det_tp += j >= 0;

    // Identity overlaps: every pair at or above the threshold.
    for (const MotRow* g : G)
      for (const MotRow* h : H)
        if (iou(g->box, h->box) >= thr) ++overlap[{g->id, h->id}];

    // CLEAR-MOT: keep the correspondences of earlier frames that still hold, then match the rest.
    std::vector<int> g_to_h(G.size(), -1);
    std::vector<bool> h_taken(H.size(), false);
    for (std::size_t i = 0; i < G.size(); ++i) {
      const auto it = last_match.find(G[i]->id);
      if (it == last_match.end()) continue;
      for (std::size_t j = 0; j < H.size(); ++j)
        if (!h_taken[j] && H[j]->id == it->second && iou(G[i]->box, H[j]->box) >= thr) {
          g_to_h[i] = static_cast<int>(j);
          h_taken[j] = true;
          break;
        }
    }
    std::vector<const MotRow*> G_rest, H_rest;
    std::vector<int> gi, hj;
    for (std::size_t i = 0; i < G.size(); ++i)
      if (g_to_h[i] < 0) G_rest.push_back(G[i]), gi.push_back(static_cast<int>(i));
    for (std::size_t j = 0; j < H.size(); ++j)
      if (!h_taken[j]) H_rest.push_back(H[j]), hj.push_back(static_cast<int>(j));
    const std::vector<int> m = matchBoxes(G_rest, H_rest, thr);
    for (std::size_t k = 0; k < m.size(); ++k) {
      if (m[k] < 0) continue;
      const int i = gi[k], j = hj[m[k]];
      g_to_h[i] = j;
      h_taken[j] = true;
      const auto it = last_match.find(G[i]->id);
      if (it != last_match.end() && it->second != H[j]->id) ++s.id_switches;
    }
    for (std::size_t i = 0; i < G.size(); ++i) {
      if (g_to_h[i] < 0) {
        ++s.misses;
        continue;
      }
      ++s.matches;
      iou_sum += iou(G[i]->box, H[g_to_h[i]]->box);
      last_match[G[i]->id] = H[g_to_h[i]]->id;
    }
    for (std::size_t j = 0; j < H.size(); ++j) s.false_positives += !h_taken[j];
  }

  // Identities: the truth-id to hypothesis-id assignment with the most matched frames.
  const std::vector<int> tids(truth_ids.begin(), truth_ids.end()), hids(hyp_ids.begin(), hyp_ids.end());
  const int nt = static_cast<int>(tids.size()), nh = static_cast<int>(hids.size());
  std::vector<double> cost(static_cast<std::size_t>(nt) * nh, 0.0);
  for (const auto& [key, count] : overlap) {
    const int i = static_cast<int>(std::lower_bound(tids.begin(), tids.end(), key.first) - tids.begin());
    const int j = static_cast<int>(std::lower_bound(hids.begin(), hids.end(), key.second) - hids.begin());
    cost[static_cast<std::size_t>(i) * nh + j] = -static_cast<double>(count);
  }
  const std::vector<int> id_match = assignMinCost(cost, nt, nh);
  for (int i = 0; i < nt; ++i)
    if (id_match[i] >= 0) s.idtp += static_cast<long>(-cost[static_cast<std::size_t>(i) * nh + id_match[i]]);
  s.truth_ids = nt;
  s.hypothesis_ids = nh;
  s.idfn = s.truths - s.idtp;
  s.idfp = s.hypotheses - s.idtp;

  auto ratio = [](double a, double b) { return b > 0.0 ? a / b : 0.0; };
  s.det_precision = ratio(s.det_tp, s.hypotheses);
  s.det_recall = ratio(s.det_tp, s.truths);
  s.mota = s.truths > 0 ? 1.0 - static_cast<double>(s.misses + s.false_positives + s.id_switches) / s.truths : 0.0;
  s.motp = ratio(iou_sum, s.matches);
  s.idp = ratio(s.idtp, s.hypotheses);
  s.idr = ratio(s.idtp, s.truths);
  s.idf1 = ratio(2.0 * s.idtp, s.truths + s.hypotheses);
  return s;
}

}  // namespace slam::detection
