// SPDX-License-Identifier: MIT
// eval/dtw.hpp: dynamic time warping between two multi-dimensional sequences.
//
// Sakoe & Chiba (1978). Three steps, each exposed so they can be tested on their own:
//  cost matrix      C[i][j] = || a_i - b_j ||  (Euclidean over `dims` channels)
//  accumulated cost D[0][0] = C[0][0],
//                   D[i][j] = C[i][j] + min(D[i-1][j], D[i][j-1], D[i-1][j-1])
//                   (cells outside the Sakoe-Chiba band |i - j| <= band are +inf)
//  backtracking     from (n-1, m-1) to (0, 0), stepping to the predecessor with the least
//                   accumulated cost (ties: diagonal, then i-1, then j-1).
// D[n-1][m-1] is the least total cost over all monotone, continuous paths from (0,0) to
// (n-1,m-1) with steps (1,0), (0,1), (1,1) inside the band; the returned path attains it.
// Used by eval/rhythm.hpp (the S3 paper's Section 4.3) to align head rotation with gaze.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <utility>
#include <vector>

namespace s3gaze::eval {

/// a: n rows of `dims` values (row-major), b: m rows. Fills C (n*m, row-major).
inline void dtw_cost_matrix(const double* a, std::size_t n, const double* b, std::size_t m,
                            std::size_t dims, std::vector<double>& C) {
  C.assign(n * m, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      double s = 0.0;
      for (std::size_t d = 0; d < dims; ++d) {
        const double e = a[i * dims + d] - b[j * dims + d];
        s += e * e;
      }
      C[i * m + j] = std::sqrt(s);
    }
}

/// Accumulated cost D (n*m) from C. band = max |i - j| allowed (use a huge value for none).
inline void dtw_accumulate(const std::vector<double>& C, std::size_t n, std::size_t m,
                           std::size_t band, std::vector<double>& D) {
  const double inf = std::numeric_limits<double>::infinity();
  D.assign(n * m, inf);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t off = i > j ? i - j : j - i;
      if (off > band) continue;
      double best;
      if (i == 0 && j == 0) {
        best = 0.0;
      } else {
        best = inf;
        if (i > 0 && j > 0 && D[(i - 1) * m + (j - 1)] < best) best = D[(i - 1) * m + (j - 1)];
        if (i > 0 && D[(i - 1) * m + j] < best) best = D[(i - 1) * m + j];
        if (j > 0 && D[i * m + (j - 1)] < best) best = D[i * m + (j - 1)];
      }
      D[i * m + j] = best + C[i * m + j];
    }
}

/// Optimal path (pairs (i, j), from (0,0) to (n-1,m-1)) from the accumulated cost.
inline std::vector<std::pair<std::size_t, std::size_t>> dtw_backtrack(
    const std::vector<double>& D, std::size_t n, std::size_t m) {
  std::vector<std::pair<std::size_t, std::size_t>> path;
  if (n == 0 || m == 0) return path;
  std::size_t i = n - 1, j = m - 1;
  path.emplace_back(i, j);
  while (i > 0 || j > 0) {
    if (i == 0) {
      --j;
    } else if (j == 0) {
      --i;
    } else {
      const double dg = D[(i - 1) * m + (j - 1)], up = D[(i - 1) * m + j], lf = D[i * m + (j - 1)];
      if (dg <= up && dg <= lf) {
        --i;
        --j;
      } else if (up <= lf) {
        --i;
      } else {
        --j;
      }
    }
    path.emplace_back(i, j);
  }
  std::vector<std::pair<std::size_t, std::size_t>> fwd(path.rbegin(), path.rend());
  return fwd;
}

struct dtw_result {
  double cost = 0.0;  ///< D[n-1][m-1]: the total cost along the optimal path
  std::vector<std::pair<std::size_t, std::size_t>> path;
};

/// The whole DTW. band = max |i - j| (default: unconstrained).
inline dtw_result dtw(const double* a, std::size_t n, const double* b, std::size_t m,
                      std::size_t dims,
                      std::size_t band = std::numeric_limits<std::size_t>::max()) {
  dtw_result r;
  if (n == 0 || m == 0) return r;
  const std::size_t diff = n > m ? n - m : m - n;
  if (band < diff) band = diff;  // the end cell must be reachable
  std::vector<double> C, D;
  dtw_cost_matrix(a, n, b, m, dims, C);
  dtw_accumulate(C, n, m, band, D);
  r.cost = D[n * m - 1];
  r.path = dtw_backtrack(D, n, m);
  return r;
}

/// Subsequence DTW with a band: aligns all of `a` (n rows) with a stretch of `b` (m rows)
/// that may start and end anywhere, path cells restricted to |j - (i + offset)| <= band.
///   D[0][j] = C[0][j] (free start), D[i][j] = C[i][j] + min(D[i-1][j], D[i][j-1],
///   D[i-1][j-1]); cost = min_j D[n-1][j] (free end), backtracked from that cell to row 0.
/// With b = a longer context around a's time span (offset = frames of context before it),
/// alignments near the window edges can reach the gaze just outside the window, which a
/// plain DTW cannot (it must pair first with first and last with last).
inline dtw_result dtw_subsequence(const double* a, std::size_t n, const double* b, std::size_t m,
                                  std::size_t dims, std::size_t band, std::size_t offset) {
  dtw_result r;
  if (n == 0 || m == 0) return r;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> C, D(n * m, inf);
  dtw_cost_matrix(a, n, b, m, dims, C);
  const auto in_band = [&](std::size_t i, std::size_t j) {
    const std::size_t c = i + offset;
    return (j > c ? j - c : c - j) <= band;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < m; ++j) {
      if (!in_band(i, j)) continue;
      double best = i == 0 ? 0.0 : inf;
      if (i > 0 && j > 0 && D[(i - 1) * m + (j - 1)] < best) best = D[(i - 1) * m + (j - 1)];
      if (i > 0 && D[(i - 1) * m + j] < best) best = D[(i - 1) * m + j];
      if (j > 0 && D[i * m + (j - 1)] < best) best = D[i * m + (j - 1)];
      D[i * m + j] = best + C[i * m + j];
    }
  std::size_t jend = m;
  r.cost = inf;
  for (std::size_t j = 0; j < m; ++j)
    if (D[(n - 1) * m + j] < r.cost) {
      r.cost = D[(n - 1) * m + j];
      jend = j;
    }
  if (jend == m) return r;  // band outside b: no path
  std::size_t i = n - 1, j = jend;
  std::vector<std::pair<std::size_t, std::size_t>> path;
  path.emplace_back(i, j);
  while (i > 0) {
    double dg = inf, up = inf, lf = inf;
    if (j > 0) dg = D[(i - 1) * m + (j - 1)];
    up = D[(i - 1) * m + j];
    if (j > 0) lf = D[i * m + (j - 1)];
    if (dg <= up && dg <= lf) {
      --i;
      --j;
    } else if (up <= lf) {
      --i;
    } else {
      --j;
    }
    path.emplace_back(i, j);
  }
  r.path.assign(path.rbegin(), path.rend());
  return r;
}

}  // namespace s3gaze::eval
