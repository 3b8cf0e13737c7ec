// The batched L-BFGS kernels and driver on the CPU motion backend, on analytic functions with
// known minima (Rosenbrock, ill-conditioned quadratics), plus the smoothness cost's gradient
// against central finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "vapr/planner/motion/lbfgs_solver.h"
#include "vapr/core/error.h"

namespace vapr::planner::motion {
namespace {

/// f(x) = sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2 (minimum 0 at all ones), or the quadratic
/// 0.5 sum_i a_i (x_i - c_i)^2 (minimum 0 at c), evaluated on the host (CPU backend memory).
class AnalyticObjective : public BatchObjective {
 public:
  enum Kind { kRosenbrock, kQuadratic };
  AnalyticObjective(Kind kind, int candidates, int n)
      : kind_(kind), n_(n), q_(candidates * n), grad_(candidates * n), cost_(candidates) {
    for (int i = 0; i < n; ++i) {
      a_.push_back(std::pow(1000.0, i / double(n > 1 ? n - 1 : 1)));  // condition number 1000
      c_.push_back(0.5 * std::sin(i + 1.0));
    }
  }
  float* candidates() override { return q_.data(); }
  ReduceInputs evaluate(const float** grad) override {
    ++evaluations_;
    const int count = static_cast<int>(cost_.size());
    for (int k = 0; k < count; ++k) {
      const float* x = &q_[static_cast<size_t>(k) * n_];
      float* g = &grad_[static_cast<size_t>(k) * n_];
      double f = 0;
      for (int i = 0; i < n_; ++i) g[i] = 0;
      if (kind_ == kRosenbrock) {
        for (int i = 0; i + 1 < n_; ++i) {
          const double t = x[i + 1] - double(x[i]) * x[i], u = 1 - double(x[i]);
          f += 100 * t * t + u * u;
          g[i] += static_cast<float>(-400 * t * x[i] - 2 * u);
          g[i + 1] += static_cast<float>(200 * t);
        }
      } else {
        for (int i = 0; i < n_; ++i) {
          const double e = x[i] - c_[i];
          f += 0.5 * a_[i] * e * e;
          g[i] = static_cast<float>(a_[i] * e);
        }
      }
      cost_[k] = static_cast<float>(f);
    }
    *grad = grad_.data();
    ReduceInputs in;
    in.cost[0] = cost_.data();
    in.items_per_candidate = 1;
    return in;
  }
  const std::vector<double>& centre() const { return c_; }
  int evaluations() const { return evaluations_; }

 private:
  Kind kind_;
  int n_;
  std::vector<float> q_, grad_, cost_;
  std::vector<double> a_, c_;
  int evaluations_ = 0;
};

LbfgsOptions options(int history, float max_step) {
  LbfgsOptions o;
  o.history = history;
  o.line_search.count = 6;
  const float alphas[] = {1.f, 0.5f, 0.25f, 0.1f, 0.03f, 0.01f};
  for (int i = 0; i < 6; ++i) o.line_search.alpha[i] = alphas[i];
  o.line_search.max_step = max_step;
  return o;
}

TEST(Lbfgs, RosenbrockFromManyStartsReachesTheMinimum) {
  auto backend = make_cpu_motion_backend();
  const int seeds = 16, n = 2;
  const LbfgsOptions opt = options(8, 0.5f);
  LbfgsSolver solver(*backend, seeds, n, opt);
  AnalyticObjective obj(AnalyticObjective::kRosenbrock, seeds * opt.line_search.count, n);
  std::mt19937 gen(7);
  std::vector<float> x0;
  for (int i = 0; i < seeds * n; ++i) x0.push_back(std::uniform_real_distribution<float>(-2.f, 2.f)(gen));
  x0[0] = -1.2f;  // the classic start
  x0[1] = 1.f;
  solver.reset(seeds, x0);
  solver.run(obj, 300);
  const std::vector<float> x = solver.x(), f = solver.f();
  for (int b = 0; b < seeds; ++b) {
    EXPECT_NEAR(x[b * n], 1.f, 2e-3f) << "seed " << b;
    EXPECT_NEAR(x[b * n + 1], 1.f, 4e-3f) << "seed " << b;
    EXPECT_LT(f[b], 1e-5f) << "seed " << b;
  }
}

TEST(Lbfgs, TenDimensionalRosenbrock) {
  auto backend = make_cpu_motion_backend();
  const int seeds = 4, n = 10;
  const LbfgsOptions opt = options(10, 0.5f);
  LbfgsSolver solver(*backend, seeds, n, opt);
  AnalyticObjective obj(AnalyticObjective::kRosenbrock, seeds * opt.line_search.count, n);
  std::vector<float> x0(seeds * n);
  for (int i = 0; i < seeds * n; ++i) x0[i] = (i % 2 == 0) ? -1.2f : 1.f;
  for (int b = 1; b < seeds; ++b) x0[b * n] = 0.3f * b;
  solver.reset(seeds, x0);
  solver.run(obj, 600);
  const std::vector<float> x = solver.x();
  for (int b = 0; b < seeds; ++b)
    for (int i = 0; i < n; ++i) EXPECT_NEAR(x[b * n + i], 1.f, 1e-2f) << "seed " << b << " x" << i;
}

TEST(Lbfgs, IllConditionedQuadraticAndTheHistoryHelps) {
  auto backend = make_cpu_motion_backend();
  const int seeds = 3, n = 20;
  std::vector<float> x0(seeds * n);
  for (int i = 0; i < seeds * n; ++i) x0[i] = 0.1f * static_cast<float>((i * 7) % 11) - 0.5f;
  float f_long = 0, f_short = 0;
  for (int history : {1, 10}) {
    const LbfgsOptions opt = options(history, 1.f);
    LbfgsSolver solver(*backend, seeds, n, opt);
    AnalyticObjective obj(AnalyticObjective::kQuadratic, seeds * opt.line_search.count, n);
    solver.reset(seeds, x0);
    solver.run(obj, 40);
    const std::vector<float> f = solver.f();
    float worst = 0;
    for (float v : f) worst = std::max(worst, v);
    (history == 1 ? f_short : f_long) = worst;
    if (history == 10) {
      solver.run(obj, 60);
      const std::vector<float> x = solver.x();
      for (int b = 0; b < seeds; ++b)
        for (int i = 0; i < n; ++i) EXPECT_NEAR(x[b * n + i], obj.centre()[i], 1e-3) << "seed " << b;
    }
  }
  EXPECT_LT(f_long, 0.1f * f_short) << "history 10 should beat history 1 after 40 iterations";
}

TEST(Lbfgs, MaskedVariablesStayFixedAndCostNeverRises) {
  auto backend = make_cpu_motion_backend();
  const int seeds = 2, n = 6;
  const LbfgsOptions opt = options(5, 0.2f);
  LbfgsSolver solver(*backend, seeds, n, opt);
  AnalyticObjective obj(AnalyticObjective::kQuadratic, seeds * opt.line_search.count, n);
  std::vector<float> x0(seeds * n, 2.f);
  const std::vector<float> mask = {0, 1, 1, 1, 1, 0};
  solver.reset(seeds, x0, mask);
  solver.run(obj, 0);
  float previous = solver.f()[0];
  for (int it = 0; it < 50; ++it) {
    solver.run(obj, 1);
    const float now = solver.f()[0];
    EXPECT_LE(now, previous) << "iteration " << it;
    previous = now;
  }
  const std::vector<float> x = solver.x();
  for (int b = 0; b < seeds; ++b) {
    EXPECT_EQ(x[b * n], 2.f);
    EXPECT_EQ(x[b * n + 5], 2.f);
    for (int i = 1; i < 5; ++i) EXPECT_NEAR(x[b * n + i], obj.centre()[i], 1e-3);
  }
}

TEST(Lbfgs, RejectsBadOptionsWithAMessage) {
  auto backend = make_cpu_motion_backend();
  LbfgsOptions o;
  o.history = 0;
  EXPECT_THROW(
      {
        try {
          LbfgsSolver s(*backend, 4, 3, o);
        } catch (const ConfigError& e) {
          EXPECT_NE(std::string(e.what()).find("history 0"), std::string::npos);
          throw;
        }
      },
      ConfigError);
  o.history = 4;
  o.line_search.alpha[1] = -1.f;
  EXPECT_THROW(LbfgsSolver(*backend, 4, 3, o), ConfigError);
  o.line_search.alpha[1] = 0.5f;
  LbfgsSolver s(*backend, 4, 3, o);
  EXPECT_THROW(s.reset(5, std::vector<float>(15)), ConfigError);
  EXPECT_THROW(s.reset(2, std::vector<float>(5)), ConfigError);
}

struct Identity {
  float operator()(float v, ReduceOp) const { return v; }
};

double smooth_cost_double(const std::vector<double>& q, const SmoothnessParams& sp) {
  const int H = sp.horizon, dof = sp.dof;
  auto P = [&](int p, int j) { return q[std::clamp(p - 2, 0, H - 1) * dof + j]; };
  double c = 0;
  for (int j = 0; j < dof; ++j) {
    for (int k = 0; k <= H + 2; ++k) c += sp.w_vel * std::pow(P(k + 1, j) - P(k, j), 2);
    for (int k = 0; k <= H + 1; ++k) c += sp.w_acc * std::pow(P(k + 2, j) - 2 * P(k + 1, j) + P(k, j), 2);
    for (int k = 0; k <= H; ++k)
      c += sp.w_jerk * std::pow(P(k + 3, j) - 3 * P(k + 2, j) + 3 * P(k + 1, j) - P(k, j), 2);
  }
  return c;
}

TEST(Smoothness, CostAndGradientMatchAnIndependentDoubleReference) {
  SmoothnessParams sp;
  sp.horizon = 9;
  sp.dof = 3;
  sp.w_vel = 0.7f;
  sp.w_acc = 2.f;
  sp.w_jerk = 0.4f;
  std::mt19937 gen(3);
  std::vector<float> q(sp.horizon * sp.dof);
  for (float& v : q) v = std::uniform_real_distribution<float>(-1.f, 1.f)(gen);
  std::vector<float> grad(q.size(), 0.25f);  // the body adds to what is there
  float cost = 0;
  smoothness_body(sp, q.data(), grad.data(), &cost, 0, 1, Identity{});
  std::vector<double> qd(q.begin(), q.end());
  EXPECT_NEAR(cost, smooth_cost_double(qd, sp), 1e-4 * smooth_cost_double(qd, sp));
  for (size_t e = 0; e < q.size(); ++e) {
    const int h = static_cast<int>(e) / sp.dof;
    if (h == 0 || h == sp.horizon - 1) {
      EXPECT_EQ(grad[e], 0.25f);  // fixed ends get nothing
      continue;
    }
    std::vector<double> hi = qd, lo = qd;
    hi[e] += 1e-6;
    lo[e] -= 1e-6;
    const double fd = (smooth_cost_double(hi, sp) - smooth_cost_double(lo, sp)) / 2e-6;
    EXPECT_NEAR(grad[e] - 0.25f, fd, 1e-3 + 1e-4 * std::abs(fd)) << "element " << e;
  }
}

}  // namespace
}  // namespace vapr::planner::motion
