#include "slam/detection/assignment.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace slam::detection {

namespace {

// Square-free core: n <= m, every row assigned; returns row -> column. a is n x m, row-major.
// Rows are added one at a time; each addition grows a shortest-path tree over the columns in
// reduced costs (a[i][j] - u[i] - v[j] >= 0) until it reaches a free column, then the
// potentials are moved by the path lengths and the path is flipped.
std::vector<int> solveRowsInto(const std::vector<double>& a, int n, int m) {
  assert(n <= m);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> owner(m + 1, 0);  // owner[j]: the row (1-based) holding column j; column 0 is the root
  std::vector<int> via(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    owner[0] = i;
    int j0 = 0;
    std::vector<double> dist(m + 1, inf);
    std::vector<bool> done(m + 1, false);
    do {
      done[j0] = true;
      const int i0 = owner[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (done[j]) continue;
        const double reduced = a[static_cast<std::size_t>(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
        if (reduced < dist[j]) {
          dist[j] = reduced;
          via[j] = j0;
        }
        if (dist[j] < delta) {
          delta = dist[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (done[j]) {
          u[owner[j]] += delta;
          v[j] -= delta;
        } else {
          dist[j] -= delta;
        }
      }
      j0 = j1;
    } while (owner[j0] != 0);
    do {  // flip the augmenting path back to the root
      const int j1 = via[j0];
      owner[j0] = owner[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j)
    if (owner[j] != 0) col_of_row[owner[j] - 1] = j - 1;
  return col_of_row;
}

}  // namespace

std::vector<int> assignMinCost(const std::vector<double>& cost, int rows, int cols, const std::vector<bool>& allowed) {
  assert(cost.size() == static_cast<std::size_t>(rows) * cols);
  assert(allowed.empty() || allowed.size() == cost.size());
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  auto isAllowed = [&](int r, int c) { return allowed.empty() || allowed[static_cast<std::size_t>(r) * cols + c]; };
  // A forbidden pair costs more than any set of allowed pairs, so the optimum uses as few as
  // possible (as many allowed pairs as possible), and they are dropped afterwards.
  double lo = 0.0, span = 0.0;
  bool any = false;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (isAllowed(r, c)) {
        const double x = cost[static_cast<std::size_t>(r) * cols + c];
        lo = any ? std::min(lo, x) : x;
        any = true;
      }
  if (!any) return result;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      if (isAllowed(r, c)) span += std::abs(cost[static_cast<std::size_t>(r) * cols + c] - lo);
  const double forbidden = (span + 1.0) * 2.0 * (std::min(rows, cols) + 1);
  const bool transpose = rows > cols;
  const int n = transpose ? cols : rows, m = transpose ? rows : cols;
  std::vector<double> a(static_cast<std::size_t>(n) * m);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const int r = transpose ? j : i, c = transpose ? i : j;
      a[static_cast<std::size_t>(i) * m + j] =
          isAllowed(r, c) ? cost[static_cast<std::size_t>(r) * cols + c] - lo : forbidden;
    }
  const std::vector<int> match = solveRowsInto(a, n, m);
  for (int i = 0; i < n; ++i) {
    const int r = transpose ? match[i] : i, c = transpose ? i : match[i];
    if (r >= 0 && c >= 0 && isAllowed(r, c)) result[r] = c;
  }
  return result;
}

}  // namespace slam::detection
