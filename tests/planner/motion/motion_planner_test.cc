// The planner end to end on the CPU backend (the CI check that plans without a GPU): two
// bookshelf_small_panda problems with small seed counts, judged by the independent
// validator; a problem made infeasible on purpose (goal inside an obstacle) fails; and the
// validator's own checks (FK against the data set's goal poses, limits, timing, collisions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "vapr/planner/motion/motion_planner.h"
#include "vapr/planner/motion/plan_bench.h"
#include "vapr/planner/motion/validator.h"
#include "tests/planner/planner_data.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"

namespace vapr::planner::motion {
namespace {

using test::panda;
using test::problem;
const std::vector<MbmProblem>& problems() { return test::mbm(); }

const Validator& validator() {
  static const Validator v(panda(), vapr::data_dir() / "robots" / "franka" / "spheres.yaml");
  return v;
}

PlannerOptions small_options() {
  PlannerOptions o;
  o.ik_seeds = 32;
  o.to_seeds = 2;
  o.max_attempts = 2;
  o.graph_samples = 150;
  return o;
}

ValidatorOptions validator_options(bool rule) {
  ValidatorOptions v;
  v.exclude_grasp_target = rule;
  return v;
}

TEST(Validator, ForwardKinematicsReachesTheDataSetsGoalPoses) {
  // goal_pose is FK of the MBM goal configuration (data/mbm/README.md): 0.01-9 mm apart.
  int checked = 0;
  for (const MbmProblem& p : problems()) {
    if (p.goal_ik.empty() || p.index % 10 != 0) continue;
    const Eigen::Matrix4d hand = validator().hand_pose(p.goal_ik[0]);
    const Eigen::Vector3d gp(p.goal_position[0], p.goal_position[1], p.goal_position[2]);
    EXPECT_LT((hand.topRightCorner<3, 1>() - gp).norm(), 0.01) << p.id();
    ++checked;
  }
  EXPECT_GE(checked, 80);
}

TEST(Validator, RejectsBadTrajectoriesWithReasons) {
  const MbmProblem& p = problem("bookshelf_small_panda", 0);
  const std::vector<double> goal = p.goal_ik[0];
  std::vector<std::vector<double>> traj;
  for (int h = 0; h < 32; ++h) {
    std::vector<double> q(7);
    for (int j = 0; j < 7; ++j) q[j] = p.start[j] + (goal[j] - p.start[j]) * h / 31.0;
    traj.push_back(q);
  }
  const ValidatorOptions vo = validator_options(true);
  std::vector<std::vector<double>> wrong_start = traj;
  wrong_start[0][2] += 0.01;
  EXPECT_NE(validator().check(p, wrong_start, 1.0, vo).reason.find("start"), std::string::npos);
  std::vector<std::vector<double>> outside = traj;
  outside[5][3] = 0.5;  // joint 4 upper limit is -0.0698
  EXPECT_NE(validator().check(p, outside, 1.0, vo).reason.find("outside"), std::string::npos);
  const std::string fast = validator().check(p, traj, 0.001, vo).reason;
  EXPECT_TRUE(fast.find("velocity") != std::string::npos || fast.find("acceleration") != std::string::npos ||
              fast.find("jerk") != std::string::npos)
      << fast;
  // A derivative limit alone: the same path, slow enough to break none but its velocities at
  // a step a hundredth of that.
  const double dt_ok = 1.0;
  EXPECT_EQ(validator().check(p, traj, dt_ok, vo).reason.find("jerk"), std::string::npos);
  EXPECT_NE(validator().check(p, {}, 1.0, vo).reason.find("empty"), std::string::npos);
}

// box_panda_flipped[48] starts with joint 1 exactly on its lower limit; stored in float it lands
// 5e-9 rad past it. Within the stated tolerance the robot is there; a millimetre past is not.
TEST(Validator, AcceptsALimitWithinTheFloatTolerance) {
  const MbmProblem& p = problem("bookshelf_small_panda", 0);
  std::vector<double> q = p.start;
  const double lower = panda().lower[0];
  q[0] = static_cast<float>(lower);
  ASSERT_LT(q[0], lower);  // float(-2.8973) is below the limit
  MbmProblem at_limit = p;
  at_limit.start = q;
  const ValidatorOptions vo = validator_options(true);
  EXPECT_EQ(validator().check(at_limit, {q}, 1.0, vo).reason.find("outside"), std::string::npos)
      << validator().check(at_limit, {q}, 1.0, vo).reason;
  q[0] = lower - 1e-3;
  at_limit.start = q;
  EXPECT_NE(validator().check(at_limit, {q}, 1.0, vo).reason.find("outside"), std::string::npos);
}

TEST(MotionPlanner, PlansEasyProblemsThatTheValidatorAccepts) {
  auto backend = make_cpu_motion_backend();
  MotionPlanner planner(*backend, panda(), small_options());
  for (int index : {0, 1}) {
    const MbmProblem& p = problem("bookshelf_small_panda", index);
    const PlanResult r = planner.plan(p);
    ASSERT_TRUE(r.success) << p.id();
    ASSERT_EQ(r.trajectory.size(), 32u);
    EXPECT_GT(r.dt, 0);
    EXPECT_NEAR(r.motion_time, 31 * r.dt, 1e-9);
    EXPECT_GT(r.path_length, 0);
    EXPECT_GE(r.attempts, 1);
    const Verdict v = validator().check(p, r.trajectory, r.dt, validator_options(true));
    EXPECT_TRUE(v.success) << p.id() << ": " << v.reason;
    EXPECT_LE(v.position_error, 0.005);
    EXPECT_LE(v.rotation_error, 0.05);
    EXPECT_GT(v.configurations, 32);
    // The time step is the shortest feasible one: a tenth less breaks a derivative limit.
    EXPECT_FALSE(validator().check(p, r.trajectory, 0.9 * r.dt, validator_options(true)).success);
    // Phases are timed and the kernels counted.
    ASSERT_TRUE(r.profile.count("ik"));
    ASSERT_TRUE(r.profile.count("trajopt"));
    EXPECT_GT(r.profile.at("ik").kernels.at("forward_kinematics").calls, 10);
    EXPECT_GT(r.profile.at("trajopt").kernels.at("swept_collision").calls, 10);
    EXPECT_GT(r.profile.at("trajopt").kernels.at("lbfgs_direction").calls, 10);
  }
}

// A goal that needs a joint at its limit: the perturbed copy s2's bookshelf_small_panda 20 (before
// the optimisers' results were projected onto the limits, IK reached the pose 60 times and every
// candidate was rejected, a little past a limit: "no IK solution").
TEST(MotionPlanner, PlansAGoalThatNeedsAJointAtItsLimit) {
  const std::vector<MbmProblem> copy = load_mbm(vapr::data_dir() / "mbm" / "perturbed" / "mb_set_perturbed_s2.json");
  const auto p = std::find_if(copy.begin(), copy.end(),
                              [](const MbmProblem& q) { return q.set == "bookshelf_small_panda" && q.index == 20; });
  ASSERT_NE(p, copy.end());
  auto backend = make_cpu_motion_backend();
  PlannerOptions o;  // the benchmark's default seeds (100 / 2), one attempt
  o.max_attempts = 1;
  MotionPlanner planner(*backend, panda(), o);
  const PlanResult r = planner.plan(*p);
  EXPECT_GT(r.ik.accepted, 0);
  ASSERT_TRUE(r.success);
  const Verdict v = validator().check(*p, r.trajectory, r.dt, validator_options(true));
  EXPECT_TRUE(v.success) << v.reason;
  for (const std::vector<double>& q : r.trajectory)  // inside the limits as the planner's floats hold them
    for (int j = 0; j < panda().dof(); ++j) {
      EXPECT_GE(q[j], static_cast<float>(panda().lower[j]));
      EXPECT_LE(q[j], static_cast<float>(panda().upper[j]));
    }
}

TEST(MotionPlanner, GoalInsideAnObstacleFails) {
  MbmProblem p = problem("bookshelf_small_panda", 0);
  Obstacle block;
  block.name = "block_at_goal";
  block.kind = "cuboid";
  block.dims = {0.2, 0.2, 0.2};
  block.pose = {p.goal_position[0], p.goal_position[1], p.goal_position[2], 1, 0, 0, 0};
  p.obstacles.push_back(block);
  auto backend = make_cpu_motion_backend();
  PlannerOptions o = small_options();
  o.max_attempts = 1;
  MotionPlanner planner(*backend, panda(), o);
  const PlanResult r = planner.plan(p);
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.ik_solutions, 0);
  // And the validator rejects the trajectory that solves the unblocked problem.
  MotionPlanner free_planner(*backend, panda(), small_options());
  const PlanResult ok = free_planner.plan(problem("bookshelf_small_panda", 0));
  ASSERT_TRUE(ok.success);
  const Verdict v = validator().check(p, ok.trajectory, ok.dt, validator_options(true));
  EXPECT_FALSE(v.success);
  EXPECT_NE(v.reason.find("collision"), std::string::npos) << v.reason;
}

TEST(MotionPlanner, SeedSettingsAndBadOptions) {
  PlannerOptions o;
  apply_seed_setting("default", "box_panda", &o);
  EXPECT_EQ(o.ik_seeds, 100);
  EXPECT_EQ(o.to_seeds, 2);
  apply_seed_setting("default", "cage_panda", &o);
  EXPECT_EQ(o.ik_seeds, 400);
  EXPECT_EQ(o.to_seeds, 20);
  apply_seed_setting("large", "box_panda", &o);
  EXPECT_EQ(o.ik_seeds, 2000);
  EXPECT_EQ(o.to_seeds, 100);
  try {
    apply_seed_setting("huge", "box_panda", &o);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("huge"), std::string::npos);
  }
  auto backend = make_cpu_motion_backend();
  PlannerOptions bad = small_options();
  bad.horizon = 2;
  EXPECT_THROW(MotionPlanner(*backend, panda(), bad), ConfigError);
  MotionPlanner planner(*backend, panda(), small_options());
  EXPECT_THROW(planner.set_seeds(64, 2), ConfigError);
}

TEST(PlanBench, Percentiles) {
  EXPECT_EQ(percentile({}, 50), 0);
  EXPECT_EQ(percentile({3, 1, 2}, 50), 2);
  EXPECT_EQ(percentile({1, 2, 3, 4}, 75), 3);
  EXPECT_EQ(percentile({1, 2, 3, 4}, 98), 4);
}

}  // namespace
}  // namespace vapr::planner::motion
