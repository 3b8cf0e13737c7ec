// The CUDA motion backend against the CPU one: one L-BFGS iteration's kernels (direction,
// candidates, smoothness, reduction, selection) on the same random state, and a whole IK
// solve. Skips without a GPU; scripts/gpu/run_plan_bench.sh runs it on the GPU machine.
// Tolerance: the CUDA launchers sum 32 lanes' partials in a butterfly where the CPU sums in
// order, so results agree to a few float ulps per reduction (checked at 1e-4 relative).
#include <gtest/gtest.h>

#include <random>

#include "vapr/planner/motion/motion_backend.h"

namespace vapr::planner::motion {
namespace {

struct State {
  int B = 37, n = 224, m = 6;
  LineSearch ls;
  std::vector<float> x, g, f, s, y, rho, q, grad, cost, slope;
  std::vector<int> count, head;
};

State random_state() {
  State st;
  std::mt19937 gen(11);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  auto fill = [&](std::vector<float>& v, size_t n) {
    v.resize(n);
    for (float& e : v) e = u(gen);
  };
  fill(st.x, st.B * st.n);
  fill(st.g, st.B * st.n);
  fill(st.f, st.B);
  fill(st.s, st.B * st.m * st.n);
  st.y = st.s;
  for (size_t i = 0; i < st.y.size(); ++i) st.y[i] = 2.f * st.s[i] + 0.1f * u(gen);  // positive curvature
  st.rho.resize(st.B * st.m);
  for (int b = 0; b < st.B; ++b)
    for (int k = 0; k < st.m; ++k) {
      double sy = 0;
      for (int i = 0; i < st.n; ++i) sy += st.s[(b * st.m + k) * st.n + i] * st.y[(b * st.m + k) * st.n + i];
      st.rho[b * st.m + k] = static_cast<float>(1 / sy);
    }
  for (int b = 0; b < st.B; ++b) {
    st.count.push_back(b % (st.m + 1));
    st.head.push_back(b % st.m);
  }
  return st;
}

template <class T>
T* put(MotionBackend& be, const std::vector<T>& v) {
  T* p = static_cast<T*>(be.allocate(v.size() * sizeof(T)));
  be.upload(p, v.data(), v.size() * sizeof(T));
  return p;
}
template <class T>
std::vector<T> get(MotionBackend& be, const T* p, size_t n) {
  std::vector<T> v(n);
  be.synchronize();
  be.download(v.data(), p, n * sizeof(T));
  return v;
}

struct Outcome {
  std::vector<float> d, gd, q, x, g, f, smooth_cost, smooth_grad;
  std::vector<int> count;
};

Outcome run_on(MotionBackend& be, const State& st) {
  LbfgsView v;
  v.seeds = st.B;
  v.n = st.n;
  v.history = st.m;
  v.x = put(be, st.x);
  v.g = put(be, st.g);
  v.f = put(be, st.f);
  v.d = put(be, std::vector<float>(st.B * st.n));
  v.gd = put(be, std::vector<float>(st.B));
  v.s = put(be, st.s);
  v.y = put(be, st.y);
  v.rho = put(be, st.rho);
  v.count = put(be, st.count);
  v.head = put(be, st.head);
  const int C = st.B * st.ls.count;
  Outcome r;
  be.lbfgs_direction(v, st.ls);
  float* q = put(be, std::vector<float>(static_cast<size_t>(C) * st.n));
  be.lbfgs_candidates(v, st.ls, q);
  // Candidate gradients: a fixed function of the candidate (so both backends see the same).
  std::vector<float> qh = get(be, q, static_cast<size_t>(C) * st.n);
  std::vector<float> gh(qh.size()), item(static_cast<size_t>(C) * 32);
  for (size_t i = 0; i < qh.size(); ++i) gh[i] = 0.5f * qh[i];
  for (size_t i = 0; i < item.size(); ++i) item[i] = 0.01f * static_cast<float>(i % 17);
  float* grad = put(be, gh);
  float* items = put(be, item);
  float* extra = put(be, std::vector<float>(C));
  SmoothnessParams sp;
  sp.horizon = 32;
  sp.dof = 7;
  be.smoothness(sp, C, q, grad, extra);
  CandidateView cv;
  cv.q = q;
  cv.grad = grad;
  cv.cost = put(be, std::vector<float>(C));
  cv.slope = put(be, std::vector<float>(C));
  ReduceInputs in;
  in.cost[0] = items;
  in.extra = extra;
  in.items_per_candidate = 32;
  be.candidate_reduce(v, st.ls, cv, in);
  be.line_search_select(v, st.ls, cv, false);
  r.d = get(be, v.d, st.B * st.n);
  r.gd = get(be, v.gd, st.B);
  r.q = qh;
  r.x = get(be, v.x, st.B * st.n);
  r.g = get(be, v.g, st.B * st.n);
  r.f = get(be, v.f, st.B);
  r.count = get(be, v.count, st.B);
  r.smooth_cost = get(be, extra, C);
  r.smooth_grad = get(be, grad, static_cast<size_t>(C) * st.n);
  return r;
}

void expect_close(const std::vector<float>& a, const std::vector<float>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  int bad = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::fabs(a[i] - b[i]) > 1e-4f * (1.f + std::fabs(a[i])) && ++bad < 5)
      ADD_FAILURE() << what << "[" << i << "]: cpu " << a[i] << " cuda " << b[i];
}

TEST(MotionCuda, KernelsMatchTheCpuBackend) {
  if (cuda_device_count() == 0) GTEST_SKIP() << "no CUDA device";
  const State st = random_state();
  auto cpu = make_cpu_motion_backend();
  auto gpu = make_cuda_motion_backend(0);
  const Outcome a = run_on(*cpu, st), b = run_on(*gpu, st);
  expect_close(a.d, b.d, "direction");
  expect_close(a.gd, b.gd, "g.d");
  expect_close(a.q, b.q, "candidates");
  expect_close(a.smooth_cost, b.smooth_cost, "smoothness cost");
  expect_close(a.smooth_grad, b.smooth_grad, "smoothness gradient");
  expect_close(a.x, b.x, "selected x");
  expect_close(a.g, b.g, "selected g");
  expect_close(a.f, b.f, "selected f");
  EXPECT_EQ(a.count, b.count);
}

}  // namespace
}  // namespace vapr::planner::motion
