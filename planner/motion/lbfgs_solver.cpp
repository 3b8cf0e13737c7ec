// Batched L-BFGS driver (lbfgs_solver.h).
#include "vapr/planner/motion/lbfgs_solver.h"

#include <optional>

#include <fmt/format.h>

#include "vapr/core/error.h"

namespace vapr::planner::motion {

LbfgsSolver::LbfgsSolver(MotionBackend& backend, int max_seeds, int n, const LbfgsOptions& options)
    : backend_(backend), options_(options), max_seeds_(max_seeds) {
  const LineSearch& ls = options.line_search;
  if (options.history < 1 || options.history > kMaxHistory)
    throw ConfigError(fmt::format("lbfgs: history {} outside 1..{}", options.history, kMaxHistory));
  if (ls.count < 1 || ls.count > kMaxLineSearch)
    throw ConfigError(fmt::format("lbfgs: {} line-search step scales, expected 1..{}", ls.count, kMaxLineSearch));
  for (int l = 0; l < ls.count; ++l)
    if (!(ls.alpha[l] > 0.f)) throw ConfigError(fmt::format("lbfgs: step scale {} = {} is not > 0", l, ls.alpha[l]));
  if (max_seeds < 1 || n < 1) throw ConfigError(fmt::format("lbfgs: {} seeds x {} variables", max_seeds, n));
  const size_t B = static_cast<size_t>(max_seeds), m = static_cast<size_t>(options.history), N = n;
  view_.n = n;
  view_.history = options.history;
  view_.x = static_cast<float*>(backend_.allocate(B * N * sizeof(float)));
  view_.g = static_cast<float*>(backend_.allocate(B * N * sizeof(float)));
  view_.f = static_cast<float*>(backend_.allocate(B * sizeof(float)));
  view_.d = static_cast<float*>(backend_.allocate(B * N * sizeof(float)));
  view_.gd = static_cast<float*>(backend_.allocate(B * sizeof(float)));
  view_.s = static_cast<float*>(backend_.allocate(B * m * N * sizeof(float)));
  view_.y = static_cast<float*>(backend_.allocate(B * m * N * sizeof(float)));
  view_.rho = static_cast<float*>(backend_.allocate(B * m * sizeof(float)));
  view_.count = static_cast<int*>(backend_.allocate(B * sizeof(int)));
  view_.head = static_cast<int*>(backend_.allocate(B * sizeof(int)));
  mask_ = static_cast<float*>(backend_.allocate(N * sizeof(float)));
  cand_cost_ = static_cast<float*>(backend_.allocate(B * ls.count * sizeof(float)));
  cand_slope_ = static_cast<float*>(backend_.allocate(B * ls.count * sizeof(float)));
}

LbfgsSolver::~LbfgsSolver() {
  for (void* p : {static_cast<void*>(view_.x), static_cast<void*>(view_.g), static_cast<void*>(view_.f),
                  static_cast<void*>(view_.d), static_cast<void*>(view_.gd), static_cast<void*>(view_.s),
                  static_cast<void*>(view_.y), static_cast<void*>(view_.rho), static_cast<void*>(view_.count),
                  static_cast<void*>(view_.head), static_cast<void*>(mask_), static_cast<void*>(cand_cost_),
                  static_cast<void*>(cand_slope_)})
    backend_.release(p);
}

void LbfgsSolver::reset(int seeds, const std::vector<float>& x0, const std::vector<float>& mask) {
  if (seeds < 1 || seeds > max_seeds_)
    throw ConfigError(fmt::format("lbfgs: {} seeds, buffers hold 1..{}", seeds, max_seeds_));
  if (x0.size() != static_cast<size_t>(seeds) * view_.n)
    throw ConfigError(fmt::format("lbfgs: start has {} values for {} x {}", x0.size(), seeds, view_.n));
  if (!mask.empty() && mask.size() != static_cast<size_t>(view_.n))
    throw ConfigError(fmt::format("lbfgs: mask has {} values for {} variables", mask.size(), view_.n));
  view_.seeds = seeds;
  backend_.upload(view_.x, x0.data(), x0.size() * sizeof(float));
  if (mask.empty()) {
    view_.mask = nullptr;
  } else {
    backend_.upload(mask_, mask.data(), mask.size() * sizeof(float));
    view_.mask = mask_;
  }
  backend_.fill_zero(view_.count, static_cast<size_t>(seeds) * sizeof(int));
  backend_.fill_zero(view_.head, static_cast<size_t>(seeds) * sizeof(int));
  backend_.fill_zero(view_.d, static_cast<size_t>(seeds) * view_.n * sizeof(float));
  evaluated_ = false;
}

void LbfgsSolver::step(BatchObjective& objective, bool first) {
  const LineSearch& ls = options_.line_search;
  Profiler& profiler = backend_.profiler();
  profiler.next_iteration();
  if (!first) {
    // A capture records the pairs each seed holds for the two-loop recursion: the direction's
    // cost follows them, and noisier narrow gradients keep fewer (s.y > 0 fails more often).
    const std::optional<double> pairs = profiler.capturing() ? std::optional(mean_pairs_held()) : std::nullopt;
    backend_.lbfgs_direction(view_, ls);
    if (pairs) profiler.annotate_lbfgs_pairs(*pairs);
  }
  float* q = objective.candidates();
  backend_.lbfgs_candidates(view_, ls, q);
  const float* grad = nullptr;
  const ReduceInputs in = objective.evaluate(&grad);
  CandidateView cv;
  cv.q = q;
  cv.grad = grad;
  cv.cost = cand_cost_;
  cv.slope = cand_slope_;
  backend_.candidate_reduce(view_, ls, cv, in);
  backend_.line_search_select(view_, ls, cv, first);
}

void LbfgsSolver::run(BatchObjective& objective, int iterations) {
  if (view_.seeds < 1) throw ConfigError("lbfgs: run before reset");
  if (!evaluated_) {
    step(objective, true);
    evaluated_ = true;
  }
  for (int it = 0; it < iterations; ++it) step(objective, false);
}

std::vector<float> LbfgsSolver::x() {
  std::vector<float> out(static_cast<size_t>(view_.seeds) * view_.n);
  backend_.synchronize();
  backend_.download(out.data(), view_.x, out.size() * sizeof(float));
  return out;
}

double LbfgsSolver::mean_pairs_held() {
  std::vector<int> count(static_cast<size_t>(view_.seeds));
  backend_.synchronize();
  backend_.download(count.data(), view_.count, count.size() * sizeof(int));
  double total = 0;
  for (int c : count) total += c;
  return count.empty() ? 0.0 : total / static_cast<double>(count.size());
}

std::vector<float> LbfgsSolver::f() {
  std::vector<float> out(static_cast<size_t>(view_.seeds));
  backend_.synchronize();
  backend_.download(out.data(), view_.f, out.size() * sizeof(float));
  return out;
}

}  // namespace vapr::planner::motion
