// Motion generation (motion_planner.h): IK, trajectory optimisation, graph seeding, attempts.
#include "vapr/planner/motion/motion_planner.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>

#include "vapr/planner/kernels/rng.h"
#include "vapr/core/error.h"

namespace vapr::planner::motion {
namespace {

constexpr int kCheckChunk = 4096;

LineSearch default_line_search(float max_step) {
  LineSearch ls;
  ls.count = 5;
  const float a[] = {1.f, 0.5f, 0.25f, 0.1f, 0.025f};
  for (int i = 0; i < ls.count; ++i) ls.alpha[i] = a[i];
  ls.max_step = max_step;
  return ls;
}

/// Minimum-jerk time scaling s(t) = 10 t^3 - 15 t^4 + 6 t^5.
double min_jerk(double t) { return t * t * t * (10 - 15 * t + 6 * t * t); }

uint64_t problem_key(const MbmProblem& p) {
  uint64_t h = 1469598103934665603ull;
  for (char c : p.id()) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  return h;
}

class IkObjective final : public BatchObjective {
 public:
  IkObjective(Workspace& ws, const CostParams& params) : ws_(ws), params_(params) {}
  float* candidates() override { return ws_.q(); }
  ReduceInputs evaluate(const float** grad) override {
    ws_.evaluate(params_, false);
    *grad = ws_.grad_q();
    ReduceInputs in;
    in.cost[0] = ws_.sphere_cost();
    in.cost[1] = ws_.pose_cost();
    in.cost[2] = ws_.limit_cost();
    in.items_per_candidate = 1;
    return in;
  }

 private:
  Workspace& ws_;
  CostParams params_;
};

class TrajectoryObjective final : public BatchObjective {
 public:
  TrajectoryObjective(MotionBackend& backend, Workspace& ws, const CostParams& params, const SmoothnessParams& sp,
                      float* extra)
      : backend_(backend), ws_(ws), params_(params), sp_(sp), extra_(extra) {}
  float* candidates() override { return ws_.q(); }
  ReduceInputs evaluate(const float** grad) override {
    ws_.evaluate(params_, true);
    backend_.smoothness(sp_, ws_.batch(), ws_.q(), ws_.grad_q(), extra_);
    *grad = ws_.grad_q();
    ReduceInputs in;
    in.cost[0] = ws_.sphere_cost();
    in.cost[1] = ws_.limit_cost();
    in.extra = extra_;
    in.items_per_candidate = ws_.horizon();
    return in;
  }

 private:
  MotionBackend& backend_;
  Workspace& ws_;
  CostParams params_;
  SmoothnessParams sp_;
  float* extra_;
};

}  // namespace

PlannerOptions::PlannerOptions() {
  ik_lbfgs.history = 6;
  ik_lbfgs.line_search = default_line_search(0.2f);
  to_lbfgs.history = 12;
  to_lbfgs.line_search = default_line_search(0.1f);
}

void apply_seed_setting(const std::string& setting, const std::string& set, PlannerOptions* options) {
  if (setting == "large") {
    options->ik_seeds = 2000;
    options->to_seeds = 100;
  } else if (setting == "default") {
    const bool hard = set == "cage_panda" || set == "table_pick_panda" || set == "table_under_pick_panda";
    options->ik_seeds = hard ? 400 : 100;
    options->to_seeds = hard ? 20 : 2;
  } else {
    throw ConfigError("seed setting \"" + setting + "\" unknown (expected default or large)");
  }
}

struct MotionPlanner::Impl {
  Impl(MotionBackend& backend, const Robot& robot, const PlannerOptions& o)
      : ik_ws(backend, robot.model, o.ik_seeds * o.ik_lbfgs.line_search.count, 1),
        to_ws(backend, robot.model, o.to_seeds * o.to_lbfgs.line_search.count, o.horizon),
        check_ws(backend, robot.model, kCheckChunk, 1),
        ik_solver(backend, o.ik_seeds, robot.dof(), o.ik_lbfgs),
        to_solver(backend, o.to_seeds, o.horizon * robot.dof(), o.to_lbfgs) {
    to_extra = static_cast<float*>(backend.allocate(sizeof(float) * o.to_seeds * o.to_lbfgs.line_search.count));
  }
  Workspace ik_ws, to_ws, check_ws;
  LbfgsSolver ik_solver, to_solver;
  float* to_extra = nullptr;
  std::map<std::pair<int, int>, PrecisionPlan> plans, check_plans;
  int ik_seeds = 0, to_seeds = 0;
  uint64_t key = 0;  ///< the current problem's random key
};

MotionPlanner::MotionPlanner(MotionBackend& backend, const Robot& robot, const PlannerOptions& options)
    : backend_(backend), robot_(robot), options_(options) {
  if (options.ik_seeds < 1 || options.to_seeds < 1 || options.horizon < 4)
    throw ConfigError(fmt::format("planner: {} IK seeds, {} TO seeds, horizon {} (need >= 1, >= 1, >= 4)",
                                  options.ik_seeds, options.to_seeds, options.horizon));
  if (options.max_attempts < 1) throw ConfigError("planner: max_attempts must be >= 1");
  impl_ = std::make_unique<Impl>(backend, robot, options);
  backend.profiler().set_kernel_timing(options.kernel_timing);
  impl_->ik_seeds = options.ik_seeds;
  impl_->to_seeds = options.to_seeds;
}

MotionPlanner::~MotionPlanner() { backend_.release(impl_->to_extra); }

void MotionPlanner::set_seeds(int ik_seeds, int to_seeds) {
  if (ik_seeds < 1 || ik_seeds > options_.ik_seeds || to_seeds < 1 || to_seeds > options_.to_seeds)
    throw ConfigError(fmt::format("planner: seeds {} / {} outside the allocated 1..{} / 1..{}", ik_seeds, to_seeds,
                                  options_.ik_seeds, options_.to_seeds));
  impl_->ik_seeds = ik_seeds;
  impl_->to_seeds = to_seeds;
}

namespace {
// The optimisers hold the joint limits by a soft penalty, which the pose cost (IK) or the
// collision cost (trajectories) outweighs where a goal needs a joint at its limit
// (bookshelf_small_panda 88 has joint 2 at 1.7628, its upper limit): their results end a little
// past it, and the exact checks rejected every one. Projecting them onto the limits first keeps
// the robot inside them; the checks then judge the projected configurations.
void project_onto_limits(const Robot& robot, std::vector<float>& configs) {
  const size_t dof = static_cast<size_t>(robot.dof());
  for (size_t i = 0; i < configs.size(); ++i) {
    const size_t j = i % dof;
    configs[i] = std::clamp(configs[i], static_cast<float>(robot.lower[j]), static_cast<float>(robot.upper[j]));
  }
}

const PrecisionPlan& plan_for(std::map<std::pair<int, int>, PrecisionPlan>& cache, const core::PrecisionConfig& cfg,
                              StorageMode mode, int batch, int horizon, int spheres, uint64_t seed) {
  const auto k = std::make_pair(batch, horizon);
  auto it = cache.find(k);
  if (it == cache.end()) it = cache.emplace(k, make_precision_plan(cfg, mode, batch, horizon, spheres, seed)).first;
  return it->second;
}
}  // namespace

std::vector<uint8_t> MotionPlanner::check_configs(const std::vector<float>& configs) {
  const int dof = robot_.dof();
  const size_t count = configs.size() / dof;
  std::vector<uint8_t> ok(count, 0);
  CostParams p;
  p.collision.buffer = options_.check_buffer;
  p.collision.activation = 1e-6f;
  p.collision.weight = 1.f;
  p.self.buffer = options_.check_buffer;
  p.self.weight = 1.f;
  p.pose.pos_weight = 0.f;
  p.pose.rot_weight = 0.f;
  p.limits.margin = 0.f;
  p.limits.weight = 1.f;
  const core::PrecisionConfig fp32;
  for (size_t first = 0; first < count; first += kCheckChunk) {
    const int n = static_cast<int>(std::min<size_t>(kCheckChunk, count - first));
    const PrecisionPlan& plan =
        options_.check_precision
            ? plan_for(impl_->check_plans, options_.precision, options_.storage, n, 1, robot_.spheres(), options_.seed)
            : plan_for(impl_->check_plans, fp32, StorageMode::kFakeQuant, n, 1, robot_.spheres(), 0);
    Workspace& ws = impl_->check_ws;
    ws.set_shape(n, 1, plan);
    ws.upload_q(std::vector<float>(configs.begin() + first * dof, configs.begin() + (first + n) * dof));
    ws.evaluate(p, false);
    const std::vector<float> sc = ws.download(ws.sphere_cost(), n);
    const std::vector<float> lc = ws.download(ws.limit_cost(), n);
    for (int i = 0; i < n; ++i) ok[first + i] = sc[i] == 0.f && lc[i] == 0.f;
  }
  return ok;
}

std::vector<std::vector<float>> MotionPlanner::solve_ik(const Transform& goal, const std::vector<float>& start,
                                                        int attempt, IkDiagnosis* diagnosis) {
  const int dof = robot_.dof(), B = impl_->ik_seeds, L = options_.ik_lbfgs.line_search.count;
  std::vector<float> x0(static_cast<size_t>(B) * dof);
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < dof; ++j) {
      const uint32_t w = random_word(impl_->key, RandomStream::kSeeds, static_cast<uint32_t>(b * dof + j),
                                     static_cast<uint32_t>(2 * attempt));
      const double lo = robot_.lower[j], hi = robot_.upper[j];
      x0[b * dof + j] = static_cast<float>(b == 0 && attempt == 0 ? robot_.retract[j] : lo + (hi - lo) * uniform01(w));
    }
  CostParams p;
  p.collision.buffer = options_.ik_buffer;
  p.collision.activation = options_.ik_activation;
  p.collision.weight = options_.ik_collision_weight;
  p.self.buffer = options_.ik_buffer;
  p.self.weight = options_.self_weight;
  p.pose.goal = goal;
  p.pose.pos_weight = options_.pos_weight;
  p.pose.rot_weight = options_.rot_weight;
  p.limits.margin = options_.limit_margin;
  p.limits.weight = options_.limit_weight;
  impl_->ik_ws.set_shape(
      B * L, 1,
      plan_for(impl_->plans, options_.precision, options_.storage, B * L, 1, robot_.spheres(), options_.seed));
  IkObjective objective(impl_->ik_ws, p);
  impl_->ik_solver.reset(B, x0);
  impl_->ik_solver.run(objective, options_.ik_iterations);
  std::vector<float> x = impl_->ik_solver.x();
  project_onto_limits(robot_, x);  // the pose check below judges the projected candidates

  // Acceptance: collision-free and within limits (FP32 check) and the pose within tolerance.
  const std::vector<uint8_t> free = check_configs(x);
  Workspace& ws = impl_->check_ws;  // its poses hold FK of the last chunk; recompute per chunk
  std::vector<std::pair<double, int>> accepted;
  const std::array<double, 9> rg = [&] {
    std::array<double, 9> r{};
    for (int k = 0; k < 9; ++k) r[k] = goal.r[k];
    return r;
  }();
  for (int first = 0; first < B; first += kCheckChunk) {
    const int n = std::min(kCheckChunk, B - first);
    ws.set_shape(
        n, 1,
        plan_for(impl_->check_plans, core::PrecisionConfig{}, StorageMode::kFakeQuant, n, 1, robot_.spheres(), 0));
    ws.upload_q(std::vector<float>(x.begin() + static_cast<size_t>(first) * dof,
                                   x.begin() + static_cast<size_t>(first + n) * dof));
    backend_.forward_kinematics(ws.context(), ws.q(), ws.poses());
    const std::vector<Transform> poses = ws.download_poses();
    for (int i = 0; i < n; ++i) {
      const int b = first + i;
      const Transform& ee = poses[static_cast<size_t>(i) * (dof + 1) + dof];
      double e2 = 0, tr = 0;
      for (int k = 0; k < 3; ++k) e2 += std::pow(double(ee.t[k]) - goal.t[k], 2);
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) tr += rg[3 * r + c] * ee.r[3 * r + c];
      const double angle = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0));
      const double position_error = std::sqrt(e2);
      const bool pose_ok =
          position_error <= 0.8 * options_.position_tolerance && angle <= 0.8 * options_.rotation_tolerance;
      IkDiagnosis& d = *diagnosis;
      ++d.candidates;
      d.free += free[b] ? 1 : 0;
      d.pose_ok += pose_ok ? 1 : 0;
      d.accepted += free[b] && pose_ok ? 1 : 0;
      if (position_error < d.best_position_error) {
        d.best_position_error = position_error;
        d.best_rotation_error = angle;
      }
      if (free[b]) d.best_free_position_error = std::min(d.best_free_position_error, position_error);
      if (!free[b] || !pose_ok) continue;
      double dist = 0;
      for (int j = 0; j < dof; ++j) dist += std::pow(double(x[b * dof + j]) - start[j], 2);
      accepted.push_back({dist, b});
    }
  }
  std::sort(accepted.begin(), accepted.end());
  std::vector<std::vector<float>> out;
  for (const auto& [dist, b] : accepted) {
    std::vector<float> q(x.begin() + b * dof, x.begin() + (b + 1) * dof);
    bool duplicate = false;
    for (const auto& o : out) {
      float diff = 0;
      for (int j = 0; j < dof; ++j) diff = std::max(diff, std::fabs(o[j] - q[j]));
      duplicate |= diff < 0.05f;
    }
    if (!duplicate) out.push_back(std::move(q));
  }
  return out;
}

std::vector<float> MotionPlanner::interpolate(const std::vector<float>& traj, int waypoints, double step) const {
  const int dof = robot_.dof();
  std::vector<float> out(traj.begin(), traj.begin() + dof);
  for (int h = 0; h + 1 < waypoints; ++h) {
    double span = 0;
    for (int j = 0; j < dof; ++j) span = std::max(span, std::fabs(double(traj[(h + 1) * dof + j]) - traj[h * dof + j]));
    const int pieces = std::max(1, static_cast<int>(std::ceil(span / step)));
    for (int k = 1; k <= pieces; ++k) {
      const double t = static_cast<double>(k) / pieces;
      for (int j = 0; j < dof; ++j)
        out.push_back(
            static_cast<float>(traj[h * dof + j] + t * (double(traj[(h + 1) * dof + j]) - traj[h * dof + j])));
    }
  }
  return out;
}

double MotionPlanner::time_step(const std::vector<float>& traj) const {
  const int dof = robot_.dof(), H = options_.horizon;
  auto P = [&](int p, int j) { return double(traj[std::clamp(p - 2, 0, H - 1) * dof + j]); };
  double dt = options_.min_dt;
  for (int j = 0; j < dof; ++j) {
    const double v = robot_.velocity[j], a = robot_.acceleration.empty() ? 1e9 : robot_.acceleration[j];
    const double jerk = robot_.jerk > 0 ? robot_.jerk : 1e12;
    for (int k = 0; k <= H + 2; ++k) {
      dt = std::max(dt, std::fabs(P(k + 1, j) - P(k, j)) / v);
      if (k <= H + 1) dt = std::max(dt, std::sqrt(std::fabs(P(k + 2, j) - 2 * P(k + 1, j) + P(k, j)) / a));
      if (k <= H)
        dt = std::max(dt, std::cbrt(std::fabs(P(k + 3, j) - 3 * P(k + 2, j) + 3 * P(k + 1, j) - P(k, j)) / jerk));
    }
  }
  return dt * (1 + 1e-6);
}

std::vector<float> MotionPlanner::optimise_trajectories(const std::vector<float>& seeds, int count) {
  const int dof = robot_.dof(), H = options_.horizon, L = options_.to_lbfgs.line_search.count;
  CostParams p;
  p.collision.buffer = options_.opt_buffer;
  p.collision.activation = options_.activation;
  p.collision.weight = options_.to_collision_weight;
  p.collision.sweep_steps = options_.sweep_steps;
  p.self.buffer = options_.opt_buffer;
  p.self.weight = options_.self_weight;
  p.pose.pos_weight = 0.f;  // the goal is the fixed last waypoint (an accepted IK solution)
  p.pose.rot_weight = 0.f;
  p.pose.last_step_only = true;
  p.limits.margin = options_.limit_margin;
  p.limits.weight = options_.limit_weight;
  SmoothnessParams sp;
  sp.horizon = H;
  sp.dof = dof;
  sp.w_vel = options_.w_vel;
  sp.w_acc = options_.w_acc;
  sp.w_jerk = options_.w_jerk;
  impl_->to_ws.set_shape(
      count * L, H,
      plan_for(impl_->plans, options_.precision, options_.storage, count * L, H, robot_.spheres(), options_.seed));
  std::vector<float> mask(static_cast<size_t>(H) * dof, 1.f);
  for (int j = 0; j < dof; ++j) mask[j] = mask[(H - 1) * dof + j] = 0.f;
  TrajectoryObjective objective(backend_, impl_->to_ws, p, sp, impl_->to_extra);
  impl_->to_solver.reset(count, seeds, mask);
  impl_->to_solver.run(objective, options_.to_iterations);
  std::vector<float> trajectories = impl_->to_solver.x();
  project_onto_limits(robot_, trajectories);  // waypoints: H x dof per trajectory
  return trajectories;
}

std::vector<std::vector<float>> MotionPlanner::graph_path(const std::vector<float>& start,
                                                          const std::vector<std::vector<float>>& goals, int attempt) {
  const int dof = robot_.dof(), N = options_.graph_samples;
  std::vector<float> nodes(start);
  for (const auto& g : goals) nodes.insert(nodes.end(), g.begin(), g.end());
  const int fixed = 1 + static_cast<int>(goals.size());
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < dof; ++j) {
      const uint32_t w = random_word(impl_->key, RandomStream::kSeeds, static_cast<uint32_t>(i * dof + j),
                                     static_cast<uint32_t>(2 * attempt + 1));
      nodes.push_back(static_cast<float>(robot_.lower[j] + (robot_.upper[j] - robot_.lower[j]) * uniform01(w)));
    }
  const int total = fixed + N;
  std::vector<uint8_t> free = check_configs(nodes);
  for (int i = 0; i < fixed; ++i) free[i] = 1;  // start and goals are checked elsewhere
  auto dist = [&](int a, int b) {
    double d = 0;
    for (int j = 0; j < dof; ++j) d += std::pow(double(nodes[a * dof + j]) - nodes[b * dof + j], 2);
    return std::sqrt(d);
  };
  // k nearest free neighbours of every free node; each undirected edge once.
  std::vector<std::pair<int, int>> edges;
  for (int a = 0; a < total; ++a) {
    if (!free[a]) continue;
    std::vector<std::pair<double, int>> near;
    for (int b = 0; b < total; ++b)
      if (b != a && free[b]) near.push_back({dist(a, b), b});
    const int k = std::min<int>(options_.graph_neighbours, static_cast<int>(near.size()));
    std::partial_sort(near.begin(), near.begin() + k, near.end());
    for (int i = 0; i < k; ++i) edges.push_back({std::min(a, near[i].second), std::max(a, near[i].second)});
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  // Edge checks in one batch of interior configurations.
  std::vector<float> configs;
  std::vector<std::pair<size_t, size_t>> ranges;
  for (const auto& [a, b] : edges) {
    double span = 0;
    for (int j = 0; j < dof; ++j) span = std::max(span, std::fabs(double(nodes[a * dof + j]) - nodes[b * dof + j]));
    const int pieces = std::max(1, static_cast<int>(std::ceil(span / options_.edge_step)));
    const size_t from = configs.size() / dof;
    for (int k = 1; k < pieces; ++k) {
      const double t = static_cast<double>(k) / pieces;
      for (int j = 0; j < dof; ++j)
        configs.push_back(
            static_cast<float>(nodes[a * dof + j] + t * (double(nodes[b * dof + j]) - nodes[a * dof + j])));
    }
    ranges.push_back({from, configs.size() / dof});
  }
  const std::vector<uint8_t> ok = check_configs(configs);
  std::vector<std::vector<std::pair<int, double>>> adj(total);
  for (size_t e = 0; e < edges.size(); ++e) {
    bool good = true;
    for (size_t i = ranges[e].first; i < ranges[e].second && good; ++i) good = ok[i];
    if (!good) continue;
    const double w = dist(edges[e].first, edges[e].second);
    adj[edges[e].first].push_back({edges[e].second, w});
    adj[edges[e].second].push_back({edges[e].first, w});
  }
  // Dijkstra from the start to the nearest goal.
  std::vector<double> best(total, INFINITY);
  std::vector<int> prev(total, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  best[0] = 0;
  queue.push({0, 0});
  int reached = -1;
  while (!queue.empty()) {
    const auto [d, a] = queue.top();
    queue.pop();
    if (d > best[a]) continue;
    if (a >= 1 && a < fixed) {
      reached = a;
      break;
    }
    for (const auto& [b, w] : adj[a])
      if (d + w < best[b]) {
        best[b] = d + w;
        prev[b] = a;
        queue.push({best[b], b});
      }
  }
  std::vector<std::vector<float>> path;
  for (int a = reached; a >= 0; a = prev[a])
    path.push_back(std::vector<float>(nodes.begin() + a * dof, nodes.begin() + (a + 1) * dof));
  std::reverse(path.begin(), path.end());
  return path;
}

namespace {

/// A path of nodes resampled to H waypoints evenly by joint-space arc length, with a
/// minimum-jerk time scaling.
std::vector<float> resample(const std::vector<std::vector<float>>& path, int H, int dof) {
  std::vector<double> cum{0};
  for (size_t i = 1; i < path.size(); ++i) {
    double d = 0;
    for (int j = 0; j < dof; ++j) d += std::pow(double(path[i][j]) - path[i - 1][j], 2);
    cum.push_back(cum.back() + std::sqrt(d));
  }
  std::vector<float> out;
  for (int h = 0; h < H; ++h) {
    const double s = min_jerk(static_cast<double>(h) / (H - 1)) * cum.back();
    size_t i = 1;
    while (i + 1 < cum.size() && cum[i] < s) ++i;
    const double seg = cum[i] - cum[i - 1];
    const double t = seg > 0 ? std::clamp((s - cum[i - 1]) / seg, 0.0, 1.0) : 1.0;
    for (int j = 0; j < dof; ++j)
      out.push_back(static_cast<float>(path[i - 1][j] + t * (double(path[i][j]) - path[i - 1][j])));
  }
  return out;
}

}  // namespace

PlanResult MotionPlanner::plan(const MbmProblem& problem) {
  const auto t0 = std::chrono::steady_clock::now();
  const int dof = robot_.dof(), H = options_.horizon, T = impl_->to_seeds;
  Profiler& prof = backend_.profiler();
  prof.take();  // drop anything recorded before this plan
  prof.take_trace();
  impl_->key = options_.seed ^ problem_key(problem);
  const std::vector<Obb> boxes = world_boxes(problem, options_.grasp_rule, options_.grasp);
  impl_->ik_ws.set_world(boxes);
  impl_->to_ws.set_world(boxes);
  impl_->check_ws.set_world(boxes);
  if (problem.start.size() != static_cast<size_t>(dof))
    throw ConfigError(
        fmt::format("problem {}: start has {} joints, the robot {}", problem.id(), problem.start.size(), dof));
  const std::vector<float> start(problem.start.begin(), problem.start.end());
  const Transform goal = goal_transform(problem);
  const std::vector<float> retract(robot_.retract.begin(), robot_.retract.end());
  PlanResult result;
  double best_time = INFINITY;

  // Pick the feasible trajectory with the shortest motion time among `count` candidates.
  auto take_best = [&](const std::vector<float>& trajs, int count, const std::vector<std::string>& kinds) {
    std::vector<float> all;
    std::vector<std::pair<size_t, size_t>> ranges;
    for (int b = 0; b < count; ++b) {
      const std::vector<float> t(trajs.begin() + static_cast<size_t>(b) * H * dof,
                                 trajs.begin() + static_cast<size_t>(b + 1) * H * dof);
      const std::vector<float> fine = interpolate(t, H, options_.interpolation_step);
      ranges.push_back({all.size() / dof, (all.size() + fine.size()) / dof});
      all.insert(all.end(), fine.begin(), fine.end());
    }
    const std::vector<uint8_t> ok = check_configs(all);
    for (int b = 0; b < count; ++b) {
      bool good = true;
      for (size_t i = ranges[b].first; i < ranges[b].second && good; ++i) good = ok[i];
      if (!good) continue;
      const std::vector<float> t(trajs.begin() + static_cast<size_t>(b) * H * dof,
                                 trajs.begin() + static_cast<size_t>(b + 1) * H * dof);
      const double dt = time_step(t);
      if ((H - 1) * dt >= best_time) continue;
      best_time = (H - 1) * dt;
      result.success = true;
      result.seed_kind = kinds[b];
      result.dt = dt;
      result.motion_time = (H - 1) * dt;
      result.trajectory.assign(H, std::vector<double>(dof));
      result.path_length = 0;
      for (int h = 0; h < H; ++h) {
        for (int j = 0; j < dof; ++j) result.trajectory[h][j] = t[h * dof + j];
        if (h > 0) {
          double d = 0;
          for (int j = 0; j < dof; ++j) d += std::pow(result.trajectory[h][j] - result.trajectory[h - 1][j], 2);
          result.path_length += std::sqrt(d);
        }
      }
    }
  };

  for (int attempt = 0; attempt < options_.max_attempts && !result.success; ++attempt) {
    result.attempts = attempt + 1;
    prof.set_attempt(attempt);
    prof.begin_phase("ik");
    const std::vector<std::vector<float>> goals = solve_ik(goal, start, attempt, &result.ik);
    prof.end_phase();
    result.ik_solutions = static_cast<int>(goals.size());
    if (goals.empty()) continue;
    const int K = std::min<int>(options_.ik_solutions_for_to, static_cast<int>(goals.size()));

    // Seeds: straight lines and paths via the retract configuration to the nearest goals, then
    // perturbed copies of them (a smooth bump of random direction).
    prof.begin_phase("trajopt");
    std::vector<float> seeds;
    std::vector<std::string> kinds;
    for (int b = 0; b < T; ++b) {
      const int kind = b % 2, g = (b / 2) % K;
      const std::vector<std::vector<float>> path = kind == 0
                                                       ? std::vector<std::vector<float>>{start, goals[g]}
                                                       : std::vector<std::vector<float>>{start, retract, goals[g]};
      std::vector<float> t = resample(path, H, dof);
      if (b >= 2 * K) {
        for (int j = 0; j < dof; ++j) {
          const uint32_t w = random_word(impl_->key, RandomStream::kSeeds, static_cast<uint32_t>(b * dof + j),
                                         static_cast<uint32_t>(1000 + attempt));
          const double amp = 0.6 * (uniform01(w) - 0.5);
          for (int h = 1; h + 1 < H; ++h) t[h * dof + j] += static_cast<float>(amp * std::sin(M_PI * h / (H - 1)));
        }
      }
      seeds.insert(seeds.end(), t.begin(), t.end());
      kinds.push_back(kind == 0 ? "straight" : "retract");
    }
    take_best(optimise_trajectories(seeds, T), T, kinds);
    prof.end_phase();
    if (result.success || !options_.geometric) continue;

    prof.begin_phase("geometric");
    const std::vector<std::vector<float>> path =
        graph_path(start, std::vector<std::vector<float>>(goals.begin(), goals.begin() + K), attempt);
    prof.end_phase();
    if (path.empty()) continue;
    prof.begin_phase("trajopt");
    seeds.clear();
    kinds.assign(T, "graph");
    const std::vector<float> base = resample(path, H, dof);
    for (int b = 0; b < T; ++b) seeds.insert(seeds.end(), base.begin(), base.end());
    take_best(optimise_trajectories(seeds, T), T, kinds);
    if (!result.success) take_best(base, 1, {"graph"});  // the graph path itself, re-timed
    prof.end_phase();
  }
  result.profile = prof.take();
  result.planning_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

double MotionPlanner::warm_up(const MbmProblem& problem) {
  const auto t0 = std::chrono::steady_clock::now();
  plan(problem);
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace vapr::planner::motion
