// Batched L-BFGS bodies (__host__ __device__), shared by the CPU and CUDA launchers.
//
// One optimisation problem per seed b (n variables each, history m). An iteration is:
//   direction:  d_b = -H_b g_b by the two-loop recursion (Nocedal & Wright, Alg. 7.4), with the
//               initial scaling gamma = s.y / y.y of the newest pair, masked (fixed variables
//               get 0) and clamped so that max_i |d_i| <= max_step; falls back to steepest
//               descent (history dropped) when d is not a descent direction.
//   candidates: x_{b,l} = x_b + alpha_l d_b for the L step scales alpha_l (the parallel line
//               search: all L points are evaluated in one batch of B x L).
//   reduce:     per candidate, the total cost (sum over the horizon of the item costs, plus an
//               extra per-candidate cost such as smoothness) and the slope g_{b,l} . d_b.
//   select:     per seed, the largest alpha_l meeting the strong Wolfe conditions
//               f_l <= f_0 + c1 alpha_l g.d and |g_l.d| <= c2 |g.d|; else the largest meeting
//               Armijo alone; else the lowest cost if below f_0; else no step (history
//               dropped). The chosen candidate becomes x, its gradient g, and the pair
//               (x_new - x, g_new - g) enters the history when s.y > 0 (curvature).
// Each body works on one seed with `lanes` cooperating workers: worker `lane` handles
// elements lane, lane + lanes, ...; `reduce(v, op)` combines the workers' partial values
// (sum or max) and returns the total to all of them (the CPU launcher runs one worker and
// reduce is the identity; the CUDA launcher runs a block per seed and reduces in shared
// memory). Only lane 0 writes per-seed scalars. Plain pointers, no allocation, no throw.
#pragma once

#include <cmath>
#include <cstdint>

#include "vapr/core/host_device.h"

namespace vapr::planner::motion {

inline constexpr int kMaxHistory = 32;
inline constexpr int kMaxLineSearch = 16;

enum class ReduceOp { kSum, kMax };

/// The optimiser state of B seeds in the backend's memory (row-major, seed first).
struct LbfgsView {
  int seeds = 0;                ///< B
  int n = 0;                    ///< variables per seed
  int history = 0;              ///< m (1..kMaxHistory)
  float* x = nullptr;           ///< [B, n] current point
  float* g = nullptr;           ///< [B, n] gradient at x (masked)
  float* f = nullptr;           ///< [B] cost at x
  float* d = nullptr;           ///< [B, n] search direction
  float* gd = nullptr;          ///< [B] g . d
  float* s = nullptr;           ///< [B, m, n] x differences
  float* y = nullptr;           ///< [B, m, n] gradient differences
  float* rho = nullptr;         ///< [B, m] 1 / (s . y)
  int* count = nullptr;         ///< [B] pairs held (0..m)
  int* head = nullptr;          ///< [B] slot the next pair goes to
  const float* mask = nullptr;  ///< [n] 1 for free variables, 0 for fixed; nullptr: all free
};

/// The line search's step scales and conditions.
struct LineSearch {
  int count = 4;  ///< L
  float alpha[kMaxLineSearch] = {1.f, 0.5f, 0.2f, 0.05f};
  float c1 = 1e-4f;       ///< Armijo
  float c2 = 0.9f;        ///< curvature (strong Wolfe)
  float max_step = 0.1f;  ///< clamp of max_i |d_i|
};

/// Candidate costs and slopes, L per seed, in the backend's memory.
struct CandidateView {
  const float* q = nullptr;     ///< [B*L, n] candidate points (the evaluation batch)
  const float* grad = nullptr;  ///< [B*L, n] gradients at the candidates (unmasked)
  float* cost = nullptr;        ///< [B*L] total cost
  float* slope = nullptr;       ///< [B*L] grad . d (masked)
};

VAPR_HD VAPR_FORCEINLINE float mask_of(const LbfgsView& v, int i) { return v.mask == nullptr ? 1.f : v.mask[i]; }

/// Two-loop recursion for seed b; writes d and gd.
template <class Reduce>
VAPR_HD void lbfgs_direction_body(const LbfgsView& v, const LineSearch& ls, int b, int lane, int lanes,
                                  Reduce&& reduce) {
  const int n = v.n, m = v.history;
  const float* g = v.g + static_cast<size_t>(b) * n;
  float* d = v.d + static_cast<size_t>(b) * n;
  const float* sb = v.s + static_cast<size_t>(b) * m * n;
  const float* yb = v.y + static_cast<size_t>(b) * m * n;
  const float* rho = v.rho + static_cast<size_t>(b) * m;
  const int cnt = v.count[b];
  const int head = v.head[b];
  for (int i = lane; i < n; i += lanes) d[i] = -g[i] * mask_of(v, i);
  float alpha[kMaxHistory];
  for (int k = 0; k < cnt; ++k) {
    const int slot = (head - 1 - k + 2 * m) % m;
    const float* sk = sb + static_cast<size_t>(slot) * n;
    const float* yk = yb + static_cast<size_t>(slot) * n;
    float part = 0.f;
    for (int i = lane; i < n; i += lanes) part += sk[i] * d[i];
    const float a = rho[slot] * reduce(part, ReduceOp::kSum);
    alpha[k] = a;
    for (int i = lane; i < n; i += lanes) d[i] -= a * yk[i];
  }
  if (cnt > 0) {
    const int newest = (head - 1 + m) % m;
    const float* yk = yb + static_cast<size_t>(newest) * n;
    float part = 0.f;
    for (int i = lane; i < n; i += lanes) part += yk[i] * yk[i];
    const float yy = reduce(part, ReduceOp::kSum);
    const float gamma = yy > 0.f ? 1.f / (rho[newest] * yy) : 1.f;
    for (int i = lane; i < n; i += lanes) d[i] *= gamma;
  }
  for (int k = cnt - 1; k >= 0; --k) {
    const int slot = (head - 1 - k + 2 * m) % m;
    const float* sk = sb + static_cast<size_t>(slot) * n;
    const float* yk = yb + static_cast<size_t>(slot) * n;
    float part = 0.f;
    for (int i = lane; i < n; i += lanes) part += yk[i] * d[i];
    const float beta = rho[slot] * reduce(part, ReduceOp::kSum);
    for (int i = lane; i < n; i += lanes) d[i] += (alpha[k] - beta) * sk[i];
  }
  // Descent check: a non-finite or uphill direction restarts from steepest descent.
  float part = 0.f;
  for (int i = lane; i < n; i += lanes) part += g[i] * d[i] * mask_of(v, i);
  float gd = reduce(part, ReduceOp::kSum);
  const bool restart = !(gd < 0.f);
  float big = 0.f;
  for (int i = lane; i < n; i += lanes) {
    if (restart) d[i] = -g[i] * mask_of(v, i);
    big = fmaxf(big, fabsf(d[i]));
  }
  big = reduce(big, ReduceOp::kMax);
  const float scale = big > ls.max_step ? ls.max_step / big : 1.f;
  part = 0.f;
  for (int i = lane; i < n; i += lanes) {
    d[i] *= scale;
    part += g[i] * d[i];
  }
  gd = reduce(part, ReduceOp::kSum);
  if (lane == 0) {
    v.gd[b] = gd;
    if (restart) v.count[b] = 0;
  }
}

/// Candidate point l of seed b: q[(b*L + l), i] = x[b, i] + alpha_l d[b, i].
VAPR_HD VAPR_FORCEINLINE float candidate_value(const LbfgsView& v, const LineSearch& ls, int b, int l, int i) {
  const size_t k = static_cast<size_t>(b) * v.n + i;
  return v.x[k] + ls.alpha[l] * v.d[k];
}

/// Total cost and slope of candidate c = b*L + l: item costs (items_per_candidate each, from up
/// to three arrays, nullptr for none) plus extra[c] (nullptr for none).
template <class Reduce>
VAPR_HD void candidate_reduce_body(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv,
                                   const float* cost_a, const float* cost_b, const float* cost_c, const float* extra,
                                   int items_per_candidate, int c, int lane, int lanes, Reduce&& reduce) {
  const int b = c / ls.count;
  const size_t base = static_cast<size_t>(c) * items_per_candidate;
  float part = 0.f;
  for (int h = lane; h < items_per_candidate; h += lanes) {
    if (cost_a != nullptr) part += cost_a[base + h];
    if (cost_b != nullptr) part += cost_b[base + h];
    if (cost_c != nullptr) part += cost_c[base + h];
  }
  float total = reduce(part, ReduceOp::kSum);
  if (extra != nullptr) total += extra[c];
  const float* gc = cv.grad + static_cast<size_t>(c) * v.n;
  const float* d = v.d + static_cast<size_t>(b) * v.n;
  part = 0.f;
  for (int i = lane; i < v.n; i += lanes) part += gc[i] * mask_of(v, i) * d[i];
  const float slope = reduce(part, ReduceOp::kSum);
  if (lane == 0) {
    cv.cost[c] = total - total == 0.f ? total : INFINITY;  // NaN and Inf rank last
    cv.slope[c] = slope;
  }
}

/// The line-search choice for seed b (-1: no step). `first`: x is not evaluated yet, take
/// candidate 0 (all candidates equal x when d = 0).
VAPR_HD inline int line_search_choice(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, int b,
                                      bool first) {
  if (first) return 0;
  const float f0 = v.f[b], gd0 = v.gd[b];
  int wolfe = -1, armijo = -1, lowest = -1;
  float wolfe_a = -1.f, armijo_a = -1.f, lowest_f = f0;
  for (int l = 0; l < ls.count; ++l) {
    const int c = b * ls.count + l;
    const float fl = cv.cost[c], a = ls.alpha[l];
    if (!(fl < INFINITY)) continue;
    if (fl <= f0 + ls.c1 * a * gd0) {
      if (fabsf(cv.slope[c]) <= ls.c2 * fabsf(gd0) && a > wolfe_a) {
        wolfe = l;
        wolfe_a = a;
      }
      if (a > armijo_a) {
        armijo = l;
        armijo_a = a;
      }
    }
    if (fl < lowest_f) {
      lowest = l;
      lowest_f = fl;
    }
  }
  if (wolfe >= 0) return wolfe;
  if (armijo >= 0) return armijo;
  return lowest;
}

/// Accepts the line search's choice for seed b: x, g, f and the history pair.
template <class Reduce>
VAPR_HD void line_search_select_body(const LbfgsView& v, const LineSearch& ls, const CandidateView& cv, bool first,
                                     int b, int lane, int lanes, Reduce&& reduce) {
  const int n = v.n, m = v.history;
  const int l = line_search_choice(v, ls, cv, b, first);
  if (l < 0) {
    if (lane == 0) v.count[b] = 0;  // no progress along d: restart from steepest descent
    return;
  }
  const int c = b * ls.count + l;
  float* x = v.x + static_cast<size_t>(b) * n;
  float* g = v.g + static_cast<size_t>(b) * n;
  const float* qc = cv.q + static_cast<size_t>(c) * n;
  const float* gc = cv.grad + static_cast<size_t>(c) * n;
  const int slot = v.head[b];
  float* sk = v.s + (static_cast<size_t>(b) * m + slot) * n;
  float* yk = v.y + (static_cast<size_t>(b) * m + slot) * n;
  float part = 0.f;
  for (int i = lane; i < n; i += lanes) {
    const float gi = gc[i] * mask_of(v, i);
    const float si = qc[i] - x[i], yi = gi - g[i];
    if (!first) {
      sk[i] = si;
      yk[i] = yi;
      part += si * yi;
    }
    x[i] = qc[i];
    g[i] = gi;
  }
  const float sy = reduce(part, ReduceOp::kSum);
  if (lane == 0) {
    v.f[b] = cv.cost[c];
    if (!first && sy > 1e-12f) {
      v.rho[static_cast<size_t>(b) * m + slot] = 1.f / sy;
      v.head[b] = (slot + 1) % m;
      if (v.count[b] < m) ++v.count[b];
    } else if (!first && v.count[b] == m) {
      v.count[b] = m - 1;  // the rejected pair overwrote the oldest slot: drop it
    }
  }
}

}  // namespace vapr::planner::motion
