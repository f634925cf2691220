#pragma once
// Optimal one-to-one assignment (the Hungarian method, in the shortest-augmenting-path form of
// Jonker and Volgenant, Computing 38, 1987, with dual potentials): O(n^2 m) for n <= m. Pairs
// may be forbidden (a gate, an IoU threshold); then the assignment has the most allowed pairs
// possible and, among those, the least total cost, which is what the MOT metrics and the
// tracker need. No Debian library offers this with forbidden pairs and real costs in a form
// that fits (dlib's wants integer benefits); tests/slam/test_assignment.cpp checks this one
// against brute force.

#include <vector>

namespace slam::detection {

/// cost: rows x cols, row-major (cost[r * cols + c]); allowed: the same shape (empty: all
/// allowed). Returns for each row its column, or -1 when unassigned.
std::vector<int> assignMinCost(const std::vector<double>& cost, int rows, int cols,
                               const std::vector<bool>& allowed = {});

}  // namespace slam::detection
