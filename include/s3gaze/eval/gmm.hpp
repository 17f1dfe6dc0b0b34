// SPDX-License-Identifier: MIT
// eval/gmm.hpp: a weighted two-dimensional Gaussian mixture fitted by EM, with the number of
// components chosen by BIC.
//
// The S3 paper (Section 4.2) clusters fixation directions with a Gaussian mixture and takes
// the centre of the largest cluster as the direction of the off-screen conversation partner.
// Here each point is a fixation centroid (yaw, pitch), weighted by the fixation's duration,
// so "largest" means "where the person spent the most time".
//
// EM: full covariances, regularised by adding `reg` to the diagonal; initialisation by
// k-means++ seeding drawn with s3gaze::rng (fixed seed: the fit is deterministic), several
// restarts, the best weighted log-likelihood kept. K in [1, max_components] minimises
// BIC = -2 log L + p log n with p = 6K - 1 free parameters and n the number of points.
//
// Not guaranteed: EM finds a local optimum; with fewer than ~3 points per component the
// higher K are skipped.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "../core/math.hpp"
#include "../core/rng.hpp"

namespace s3gaze::eval {

struct gmm_component {
  double weight = 0.0;
  double mean[2] = {0.0, 0.0};
  double cov[3] = {1.0, 0.0, 1.0};  ///< (xx, xy, yy)
};

struct gmm_config {
  int max_components = 5;
  int restarts = 4;
  int max_iterations = 200;
  double reg = 1e-3;          ///< added to covariance diagonals (units of the data squared)
  double tolerance = 1e-7;    ///< relative log-likelihood change that stops EM
  std::uint64_t seed = 0x6A77ull;
};

struct gmm_fit {
  std::vector<gmm_component> components;
  double log_likelihood = 0.0;
  double bic = 0.0;
  /// Index of the component with the largest weight.
  std::size_t largest() const noexcept {
    std::size_t b = 0;
    for (std::size_t k = 1; k < components.size(); ++k)
      if (components[k].weight > components[b].weight) b = k;
    return b;
  }
};

namespace detail {

inline double gauss2_log_pdf(const gmm_component& c, double x, double y) noexcept {
  const double a = c.cov[0], b = c.cov[1], d = c.cov[2];
  const double det = a * d - b * b;
  if (!(det > 0.0)) return -1e300;
  const double dx = x - c.mean[0], dy = y - c.mean[1];
  const double q = (d * dx * dx - 2.0 * b * dx * dy + a * dy * dy) / det;
  return -0.5 * q - std::log(2.0 * k_pi) - 0.5 * std::log(det);
}

inline double log_sum_exp(const double* v, std::size_t n) noexcept {
  double m = -1e300;
  for (std::size_t i = 0; i < n; ++i) m = v[i] > m ? v[i] : m;
  if (m <= -1e299) return m;
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) s += std::exp(v[i] - m);
  return m + std::log(s);
}

/// One EM run with K components from a k-means++ start. Returns the weighted log-likelihood.
inline double gmm_em_once(const std::vector<double>& x, const std::vector<double>& y,
                          const std::vector<double>& w, std::size_t K, const gmm_config& cfg,
                          rng& r, std::vector<gmm_component>& comps) {
  const std::size_t n = x.size();
  double wsum = 0.0, mx = 0.0, my = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    wsum += w[i];
    mx += w[i] * x[i];
    my += w[i] * y[i];
  }
  mx /= wsum;
  my /= wsum;
  double vx = 0.0, vy = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    vx += w[i] * (x[i] - mx) * (x[i] - mx);
    vy += w[i] * (y[i] - my) * (y[i] - my);
  }
  vx = vx / wsum + cfg.reg;
  vy = vy / wsum + cfg.reg;
  // k-means++ seeding (weighted).
  comps.assign(K, gmm_component{});
  std::vector<double> d2(n, 1e300), prob(n);
  std::size_t first = r.categorical(span<const double>(w.data(), n));
  if (first >= n) first = 0;
  comps[0].mean[0] = x[first];
  comps[0].mean[1] = y[first];
  for (std::size_t k = 1; k < K; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      const double dx = x[i] - comps[k - 1].mean[0], dy = y[i] - comps[k - 1].mean[1];
      const double dd = dx * dx + dy * dy;
      if (dd < d2[i]) d2[i] = dd;
      prob[i] = w[i] * d2[i];
    }
    std::size_t pick = r.categorical(span<const double>(prob.data(), n));
    if (pick >= n) pick = r.uniform_int(n);
    comps[k].mean[0] = x[pick];
    comps[k].mean[1] = y[pick];
  }
  for (auto& c : comps) {
    c.weight = 1.0 / static_cast<double>(K);
    c.cov[0] = vx / static_cast<double>(K);
    c.cov[1] = 0.0;
    c.cov[2] = vy / static_cast<double>(K);
  }
  std::vector<double> resp(n * K);
  std::vector<double> lp(K);
  double prev = -1e300, ll = -1e300;
  for (int it = 0; it < cfg.max_iterations; ++it) {
    // E step.
    ll = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < K; ++k)
        lp[k] = std::log(comps[k].weight > 1e-300 ? comps[k].weight : 1e-300) +
                gauss2_log_pdf(comps[k], x[i], y[i]);
      const double lse = log_sum_exp(lp.data(), K);
      ll += w[i] * lse;
      for (std::size_t k = 0; k < K; ++k) resp[i * K + k] = std::exp(lp[k] - lse);
    }
    // M step.
    for (std::size_t k = 0; k < K; ++k) {
      double nk = 0.0, sx = 0.0, sy = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double g = w[i] * resp[i * K + k];
        nk += g;
        sx += g * x[i];
        sy += g * y[i];
      }
      gmm_component& c = comps[k];
      if (nk < 1e-12) {  // dead component: re-seed on the worst-explained point
        c.weight = 1e-6;
        continue;
      }
      c.mean[0] = sx / nk;
      c.mean[1] = sy / nk;
      double cxx = 0.0, cxy = 0.0, cyy = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double g = w[i] * resp[i * K + k];
        const double dx = x[i] - c.mean[0], dy = y[i] - c.mean[1];
        cxx += g * dx * dx;
        cxy += g * dx * dy;
        cyy += g * dy * dy;
      }
      c.cov[0] = cxx / nk + cfg.reg;
      c.cov[1] = cxy / nk;
      c.cov[2] = cyy / nk + cfg.reg;
      c.weight = nk / wsum;
    }
    if (std::fabs(ll - prev) <= cfg.tolerance * std::fabs(ll) + 1e-12) break;
    prev = ll;
  }
  return ll;
}

}  // namespace detail

/// Fits a weighted 2-D Gaussian mixture to points (x[i], y[i]) with weights w[i] > 0.
/// Weights are rescaled to sum to n so the log-likelihood and BIC are on the point count.
inline gmm_fit fit_gmm(const std::vector<double>& x, const std::vector<double>& y,
                       std::vector<double> w, const gmm_config& cfg = {}) {
  gmm_fit best;
  const std::size_t n = x.size();
  if (n == 0 || y.size() != n) return best;
  if (w.size() != n) w.assign(n, 1.0);
  double ws = 0.0;
  for (double& v : w) {
    v = v > 0.0 ? v : 0.0;
    ws += v;
  }
  if (!(ws > 0.0)) {
    w.assign(n, 1.0);
    ws = static_cast<double>(n);
  }
  for (double& v : w) v *= static_cast<double>(n) / ws;
  rng base(cfg.seed);
  bool have = false;
  const int kmax = cfg.max_components < 1 ? 1 : cfg.max_components;
  for (int K = 1; K <= kmax; ++K) {
    if (K > 1 && n < static_cast<std::size_t>(3 * K)) break;
    std::vector<gmm_component> comps, best_k;
    double best_ll = -1e300;
    for (int s = 0; s < (K == 1 ? 1 : cfg.restarts); ++s) {
      rng r = base.fork(static_cast<std::uint64_t>(K * 1000 + s));
      const double ll = detail::gmm_em_once(x, y, w, static_cast<std::size_t>(K), cfg, r, comps);
      if (ll > best_ll) {
        best_ll = ll;
        best_k = comps;
      }
    }
    const double p = 6.0 * K - 1.0;
    const double bic = -2.0 * best_ll + p * std::log(static_cast<double>(n));
    if (!have || bic < best.bic) {
      best.components = best_k;
      best.log_likelihood = best_ll;
      best.bic = bic;
      have = true;
    }
  }
  return best;
}

/// Index of the component with the highest responsibility for point (px, py).
inline std::size_t gmm_assign(const gmm_fit& g, double px, double py) noexcept {
  std::size_t b = 0;
  double bl = -1e301;
  for (std::size_t k = 0; k < g.components.size(); ++k) {
    const double w = g.components[k].weight;
    const double l = std::log(w > 1e-300 ? w : 1e-300) +
                     detail::gauss2_log_pdf(g.components[k], px, py);
    if (l > bl) {
      bl = l;
      b = k;
    }
  }
  return b;
}

}  // namespace s3gaze::eval
