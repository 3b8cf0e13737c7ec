// Every cost's gradient (through backward kinematics, as the optimiser sees it) against central
// finite differences of an independent double-precision reference of the same cost, and the
// sparsity of the gradient tensors, on the CPU backend.
#include <gtest/gtest.h>

#include <array>

#include "vapr/planner/precision_plan.h"
#include "vapr/planner/motion/motion_backend.h"
#include "vapr/planner/workspace.h"
#include "tests/planner/test_support.h"

namespace vapr::planner {
namespace {

using Eigen::Vector3d;

enum CostTerm { kWorld = 1, kSelf = 2, kPose = 4, kLimit = 8 };

double ref_box_distance(const Obb& box, const Vector3d& p) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = box.pose.r[i];
  const Vector3d l = r.transpose() * (p - Vector3d(box.pose.t[0], box.pose.t[1], box.pose.t[2]));
  const Vector3d q = l.cwiseAbs() - Vector3d(box.half.x, box.half.y, box.half.z);
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

double ref_activation(double x, double eta) {
  if (x <= 0) return 0;
  return x < eta ? 0.5 * x * x / eta : x - 0.5 * eta;
}

double ref_point_cost(const std::vector<Obb>& boxes, const CollisionParams& p, const Vector3d& c, double r) {
  double cost = 0;
  for (const Obb& b : boxes) cost += ref_activation(r + p.buffer - ref_box_distance(b, c) + p.activation, p.activation);
  return p.weight * cost;
}

/// Reference cost of one trajectory (H steps of 7 joints); H == 1 is IK's point form.
double ref_cost(const std::vector<double>& traj, int horizon, const std::vector<Obb>& boxes, const CostParams& p,
                int terms, bool swept) {
  const test::Reference& ref = test::reference();
  const Robot& robot = test::panda();
  std::vector<std::vector<Vector3d>> centres;
  double cost = 0;
  for (int h = 0; h < horizon; ++h) {
    const std::vector<double> q(traj.begin() + 7 * h, traj.begin() + 7 * h + 7);
    centres.push_back(ref.sphere_centres(q));
    if (terms & kSelf)
      for (size_t i = 0; i < ref.spheres().size(); ++i)
        for (size_t j = i + 1; j < ref.spheres().size(); ++j) {
          if (ref.ignored(ref.spheres()[i].link, ref.spheres()[j].link)) continue;
          const double pen = ref.spheres()[i].radius + ref.spheres()[j].radius + p.self.buffer -
                             (centres[h][i] - centres[h][j]).norm();
          if (pen > 0) cost += p.self.weight * pen;
        }
    if ((terms & kPose) && (!p.pose.last_step_only || h == horizon - 1)) {
      const Eigen::Matrix4d ee = ref.link_pose(q, "panda_hand");
      const Vector3d e = ee.topRightCorner<3, 1>() - Vector3d(p.pose.goal.t[0], p.pose.goal.t[1], p.pose.goal.t[2]);
      double trace = 0;
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) trace += ee(a, b) * p.pose.goal.r[3 * a + b];
      cost += p.pose.pos_weight * e.squaredNorm() + p.pose.rot_weight * (3 - trace);
    }
    if (terms & kLimit)
      for (int j = 0; j < 7; ++j) {
        const double hi = q[j] - (robot.upper[j] - p.limits.margin), lo = (robot.lower[j] + p.limits.margin) - q[j];
        cost += p.limits.weight * ((hi > 0 ? hi * hi : 0) + (lo > 0 ? lo * lo : 0));
      }
  }
  if (terms & kWorld)
    for (size_t s = 1; s < ref.spheres().size(); ++s) {  // sphere 0 (panda_link0) is out of world collision
      const double r = ref.spheres()[s].radius;
      if (!swept || horizon == 1) {
        for (int h = 0; h < horizon; ++h) cost += ref_point_cost(boxes, p.collision, centres[h][s], r);
        continue;
      }
      const int k_steps = p.collision.sweep_steps;
      for (int h = 0; h + 1 < horizon; ++h)
        for (int k = 0; k < k_steps; ++k) {
          const double t = double(k) / k_steps;
          cost += ref_point_cost(boxes, p.collision, centres[h][s] + t * (centres[h + 1][s] - centres[h][s]), r);
        }
      cost += ref_point_cost(boxes, p.collision, centres[horizon - 1][s], r);
    }
  return cost;
}

struct GradientCase {
  int terms;
  int horizon;
  bool swept;
};

class CostGradient : public ::testing::TestWithParam<GradientCase> {};

TEST_P(CostGradient, MatchesCentralDifferencesOfDoubleReference) {
  const GradientCase c = GetParam();
  const Robot& robot = test::panda();
  const MbmProblem& prob = test::problem("bookshelf_small_panda", 0);
  const std::vector<Obb> boxes = world_boxes(prob);
  const int batch = c.horizon == 1 ? 24 : 3;
  auto backend = motion::make_cpu_motion_backend();
  Workspace ws(*backend, robot.model, batch, c.horizon);
  ws.set_world(boxes);
  ws.set_shape(
      batch, c.horizon,
      make_precision_plan(core::PrecisionConfig{}, StorageMode::kFakeQuant, batch, c.horizon, robot.spheres()));
  // IK: random seeds (limits exceeded on purpose for the limit cost); TO: smooth random paths.
  std::vector<float> q;
  if (c.horizon == 1) {
    q = test::random_q(batch, 11, (c.terms & kLimit) ? -0.2 : 0.05);
  } else {
    const std::vector<float> ends = test::random_q(2 * batch, 12, 0.1);
    for (int b = 0; b < batch; ++b)
      for (int h = 0; h < c.horizon; ++h)
        for (int j = 0; j < 7; ++j) {
          const float t = float(h) / float(c.horizon - 1);
          q.push_back((1 - t) * ends[14 * b + j] + t * ends[14 * b + 7 + j]);
        }
  }
  ws.upload_q(q);
  CostParams p;
  p.collision = {0.03f, 0.05f, (c.terms & kWorld) ? 1.f : 0.f, 4};
  p.self = {0.005f, (c.terms & kSelf) ? 1.f : 0.f};
  p.pose.goal = goal_transform(prob);
  p.pose.pos_weight = (c.terms & kPose) ? 2.f : 0.f;
  p.pose.rot_weight = (c.terms & kPose) ? 0.5f : 0.f;
  p.pose.last_step_only = c.horizon > 1;
  p.limits = {0.05f, (c.terms & kLimit) ? 3.f : 0.f};
  ws.evaluate(p, c.swept);
  const std::vector<float> grad = ws.download(ws.grad_q(), q.size());
  const std::vector<float> sc = ws.download(ws.sphere_cost(), batch * c.horizon);
  const std::vector<float> pc = ws.download(ws.pose_cost(), batch * c.horizon);
  const std::vector<float> lc = ws.download(ws.limit_cost(), batch * c.horizon);

  double worst = 0, scale = 0;
  int nonzero = 0;
  const int n = c.horizon * 7;
  for (int b = 0; b < batch; ++b) {
    std::vector<double> traj(q.begin() + b * n, q.begin() + (b + 1) * n);
    const double cost0 = ref_cost(traj, c.horizon, boxes, p, c.terms, c.swept);
    double kernel_cost = 0;
    for (int h = 0; h < c.horizon; ++h)
      kernel_cost += sc[b * c.horizon + h] + pc[b * c.horizon + h] + lc[b * c.horizon + h];
    EXPECT_NEAR(kernel_cost, cost0, 1e-4 * (1 + std::abs(cost0))) << "seed " << b;
    for (int i = 0; i < n; ++i) {
      constexpr double kStep = 1e-7;
      std::vector<double> plus = traj, minus = traj;
      plus[i] += kStep;
      minus[i] -= kStep;
      const double fd = (ref_cost(plus, c.horizon, boxes, p, c.terms, c.swept) -
                         ref_cost(minus, c.horizon, boxes, p, c.terms, c.swept)) /
                        (2 * kStep);
      const double g = grad[b * n + i];
      scale = std::max(scale, std::abs(fd));
      worst = std::max(worst, std::abs(g - fd) / (1e-2 + std::abs(fd)));
      nonzero += fd != 0;
      EXPECT_NEAR(g, fd, 2e-3 * (1e-1 + std::abs(fd))) << "seed " << b << " coordinate " << i;
    }
  }
  EXPECT_GT(nonzero, 4) << "the case exercises (almost) no gradient";
  RecordProperty("max_relative_error", std::to_string(worst));
  RecordProperty("max_abs_gradient", std::to_string(scale));
}

INSTANTIATE_TEST_SUITE_P(Costs, CostGradient,
                         ::testing::Values(GradientCase{kWorld, 1, false}, GradientCase{kSelf, 1, false},
                                           GradientCase{kPose, 1, false}, GradientCase{kLimit, 1, false},
                                           GradientCase{kWorld | kSelf | kPose | kLimit, 1, false},
                                           GradientCase{kWorld, 6, true}, GradientCase{kPose | kSelf, 6, true}),
                         [](const auto& param_info) {
                           const GradientCase& c = param_info.param;
                           std::string name = c.swept ? "Swept" : "Point";
                           if (c.terms & kWorld) name += "World";
                           if (c.terms & kSelf) name += "Self";
                           if (c.terms & kPose) name += "Pose";
                           if (c.terms & kLimit) name += "Limit";
                           return name;
                         });

double nonzero_fraction(const std::vector<Row4>& rows) {
  size_t n = 0;
  for (const Row4& r : rows) n += r.x != 0.f || r.y != 0.f || r.z != 0.f;
  return rows.empty() ? 0.0 : double(n) / double(rows.size());
}

TEST(GradientTensors, SparsityMeasuredAndConsistent) {
  const Robot& robot = test::panda();
  auto backend = motion::make_cpu_motion_backend();
  // IK: 256 random seeds against a bookshelf, CuRobo-like activation (2 cm), no buffer.
  const MbmProblem& prob = test::problem("bookshelf_small_panda", 1);
  constexpr int kBatch = 256;
  Workspace ws(*backend, robot.model, kBatch, 1);
  ws.set_world(world_boxes(prob));
  ws.set_shape(kBatch, 1,
               make_precision_plan(core::PrecisionConfig{}, StorageMode::kFakeQuant, kBatch, 1, robot.spheres()));
  ws.upload_q(test::random_q(kBatch, 5));
  CostParams p;
  p.pose.goal = goal_transform(prob);
  ws.evaluate(p, false);
  const auto cp = ws.download_rows(core::Tensor::kClosestPt);
  const auto ov = ws.download_rows(core::Tensor::kOutVec);
  const auto grad = ws.download_rows(core::Tensor::kGradOutSpheres);
  for (size_t i = 0; i < grad.size(); ++i) {
    const bool any =
        cp[i].x != 0.f || cp[i].y != 0.f || cp[i].z != 0.f || ov[i].x != 0.f || ov[i].y != 0.f || ov[i].z != 0.f;
    const bool g = grad[i].x != 0.f || grad[i].y != 0.f || grad[i].z != 0.f;
    EXPECT_EQ(g, any) << "row " << i;
    EXPECT_EQ(grad[i].x, cp[i].x + ov[i].x);
  }
  const double f_cp = nonzero_fraction(cp), f_ov = nonzero_fraction(ov), f_grad = nonzero_fraction(grad);
  RecordProperty("ik_random_seeds_nonzero_closest_pt", std::to_string(f_cp));
  RecordProperty("ik_random_seeds_nonzero_out_vec", std::to_string(f_ov));
  RecordProperty("ik_random_seeds_nonzero_grad_out_spheres", std::to_string(f_grad));
  std::printf("nonzero rows, IK random seeds: closest_pt %.4f out_vec %.4f grad_out_spheres %.4f\n", f_cp, f_ov,
              f_grad);
  EXPECT_GT(f_grad, 0.0);
  EXPECT_LT(f_grad, 0.5);

  // TO: the problem's start -> goal_ik straight line, 32 steps, 2 seeds.
  constexpr int kH = 32;
  Workspace to(*backend, robot.model, 2, kH);
  to.set_world(world_boxes(prob));
  to.set_shape(2, kH, make_precision_plan(core::PrecisionConfig{}, StorageMode::kFakeQuant, 2, kH, robot.spheres()));
  std::vector<float> q;
  for (int b = 0; b < 2; ++b)
    for (int h = 0; h < kH; ++h)
      for (int j = 0; j < 7; ++j) {
        const double t = double(h) / (kH - 1);
        q.push_back(float((1 - t) * prob.start[j] + t * prob.goal_ik[0][j] + (b ? 0.05 * std::sin(3.0 * t) : 0.0)));
      }
  to.upload_q(q);
  to.evaluate(p, true);
  const double f_sw = nonzero_fraction(to.download_rows(core::Tensor::kClosestPtSwept));
  const double f_to = nonzero_fraction(to.download_rows(core::Tensor::kGradOutSpheres));
  RecordProperty("to_straight_line_nonzero_closest_pt_swept", std::to_string(f_sw));
  RecordProperty("to_straight_line_nonzero_grad_out_spheres", std::to_string(f_to));
  std::printf("nonzero rows, TO straight line: closest_pt_swept %.4f grad_out_spheres %.4f\n", f_sw, f_to);
  EXPECT_GT(f_sw, 0.0);
  EXPECT_LT(f_sw, 1.0);
}

TEST(Kernels, NonFiniteJointRaisesStatus) {
  const Robot& robot = test::panda();
  auto backend = motion::make_cpu_motion_backend();
  Workspace ws(*backend, robot.model, 2, 1);
  ws.set_shape(2, 1, make_precision_plan(core::PrecisionConfig{}, StorageMode::kFakeQuant, 2, 1, robot.spheres()));
  std::vector<float> q = test::random_q(2, 1);
  ws.upload_q(q);
  ws.evaluate({}, false);
  EXPECT_EQ(ws.status(), kStatusOk);
  q[9] = std::nanf("");
  ws.upload_q(q);
  ws.evaluate({}, false);
  EXPECT_EQ(ws.status(), kStatusNonFiniteJoint);
}

}  // namespace
}  // namespace vapr::planner
