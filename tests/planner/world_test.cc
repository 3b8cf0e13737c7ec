// MotionBenchMaker loading, the world's boxes, the grasp-target rule, box distances against a
// brute-force surface search, and goal poses against FK of the problems' goal configurations.
#include <gtest/gtest.h>

#include <random>

#include "vapr/planner/kernels/collision.h"
#include "vapr/planner/kernels/kinematics.h"
#include "tests/planner/test_support.h"
#include "vapr/core/error.h"

namespace vapr::planner {
namespace {

TEST(Mbm, LoadsAllProblems) {
  const auto& all = test::mbm();
  EXPECT_EQ(all.size(), 800u);
  std::map<std::string, int> per_set;
  int marked = 0;
  for (const MbmProblem& p : all) {
    ++per_set[p.set];
    marked += p.marked_skip();
    EXPECT_EQ(p.start.size(), 7u);
    EXPECT_FALSE(p.obstacles.empty());
  }
  EXPECT_EQ(per_set.size(), 8u);
  for (const auto& [set, n] : per_set) EXPECT_EQ(n, 100) << set;
  EXPECT_EQ(marked, 1);
  EXPECT_TRUE(test::problem("table_under_pick_panda", 74).marked_skip());
}

TEST(Mbm, CylindersBecomeBoundingBoxes) {
  const MbmProblem& p = test::problem("bookshelf_small_panda", 0);
  const Obstacle* cyl = nullptr;
  for (const Obstacle& o : p.obstacles)
    if (o.name == "cylinder0") cyl = &o;
  ASSERT_NE(cyl, nullptr);
  EXPECT_NEAR(cyl->dims[0], 0.02, 1e-12);
  EXPECT_NEAR(cyl->dims[1], 0.02, 1e-12);
  EXPECT_NEAR(cyl->dims[2], 0.14, 1e-12);
  const std::vector<Obb> boxes = world_boxes(p);
  EXPECT_EQ(boxes.size(), p.obstacles.size());
}

TEST(Mbm, GraspTargetRule) {
  int cage = 0, other = 0;
  for (const MbmProblem& p : test::mbm()) {
    const int t = grasp_target(p);
    if (p.set == "cage_panda") {
      ASSERT_GE(t, 0) << p.id();
      EXPECT_NEAR(p.obstacles[t].dims[0], 0.07, 1e-9) << p.id();
      EXPECT_EQ(world_boxes(p, true).size(), p.obstacles.size() - 1);
      ++cage;
    } else {
      other += t >= 0;
    }
  }
  EXPECT_EQ(cage, 100);
  EXPECT_EQ(other, 0);
}

std::string mbm_error(const std::string& text) {
  try {
    parse_mbm(text, "t.json");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Mbm, MalformedProblemsNameProblemAndField) {
  const std::string ok_goal = R"("goal_pose": {"position_xyz": [0,0,0], "quaternion_wxyz": [1,0,0,0]}, "goal_ik": [])";
  std::string msg = mbm_error(R"({"s": [{)" + ok_goal + R"(, "obstacles": {}}]})");
  EXPECT_NE(msg.find("problem s[0]: field start: missing"), std::string::npos) << msg;
  msg = mbm_error(R"({"s": [{"start": [0,0,0,0,0,0,0], )" + ok_goal +
                  R"(, "obstacles": {"cuboid": {"c": {"dims": [1, 2], "pose": [0,0,0,1,0,0,0]}}}}]})");
  EXPECT_NE(msg.find("field obstacles.cuboid.c.dims: expected a list of 3 numbers"), std::string::npos) << msg;
  msg = mbm_error(R"({"s": [{"start": [0,0,0,0,0,0,0], )" + ok_goal +
                  R"(, "obstacles": {"cylinder": {"c": {"height": 1, "radius": 0.1, "pose": [0,0,0,0,0,0,0]}}}}]})");
  EXPECT_NE(msg.find("obstacles.cylinder.c.pose: quaternion has zero length"), std::string::npos) << msg;
  msg = mbm_error(R"({"s": [{"start": [0,0,0,0,0,0,"x"], )" + ok_goal + R"(, "obstacles": {}}]})");
  EXPECT_NE(msg.find("field start: \"x\" is not a number"), std::string::npos) << msg;
  msg = mbm_error(R"({"s": [{"start": [0,0,0,0,0,0,0], )" + ok_goal + R"(, "obstacles": {"sphere": {}}}]})");
  EXPECT_NE(msg.find("obstacles.sphere: unknown obstacle kind"), std::string::npos) << msg;
  EXPECT_NE(mbm_error("[1").find("t.json: malformed JSON at byte"), std::string::npos);
}

// Brute force: the nearest of a dense grid of points on the box's six faces; sign by an
// inside test on the box's own axes.
double brute_force_distance(const Obb& box, const Eigen::Vector3d& p, int n) {
  Eigen::Matrix3d r;
  for (int i = 0; i < 9; ++i) r(i / 3, i % 3) = box.pose.r[i];
  const Eigen::Vector3d c(box.pose.t[0], box.pose.t[1], box.pose.t[2]);
  const Eigen::Vector3d h(box.half.x, box.half.y, box.half.z);
  double best = 1e30;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = -1; side <= 1; side += 2)
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          Eigen::Vector3d l;
          l[axis] = side * h[axis];
          l[(axis + 1) % 3] = (2.0 * i / n - 1) * h[(axis + 1) % 3];
          l[(axis + 2) % 3] = (2.0 * j / n - 1) * h[(axis + 2) % 3];
          best = std::min(best, (c + r * l - p).norm());
        }
  const Eigen::Vector3d l = r.transpose() * (p - c);
  const bool inside = std::abs(l[0]) < h[0] && std::abs(l[1]) < h[1] && std::abs(l[2]) < h[2];
  return inside ? -best : best;
}

TEST(Collision, SignedDistanceMatchesBruteForce) {
  const std::vector<Obb> boxes = world_boxes(test::problem("bookshelf_small_panda", 0));
  std::mt19937 gen(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  constexpr int kGrid = 120;
  double worst = 0;
  int inside = 0;
  for (const Obb& box : boxes)
    for (int k = 0; k < 40; ++k) {
      const Eigen::Vector3d p = Eigen::Vector3d(box.pose.t[0], box.pose.t[1], box.pose.t[2]) +
                                Eigen::Vector3d(u(gen) * box.half.x, u(gen) * box.half.y, u(gen) * box.half.z) +
                                0.05 * Eigen::Vector3d(u(gen), u(gen), u(gen));
      const BoxDistance d = box_signed_distance(box, {float(p[0]), float(p[1]), float(p[2])});
      const double ref = brute_force_distance(box, p, kGrid);
      // Grid spacing bounds the brute force's excess: half the largest cell diagonal.
      const double cell = 2.0 * std::max({box.half.x, box.half.y, box.half.z}) / kGrid;
      // The grid's nearest point is never nearer than the true one, and at most a cell away.
      EXPECT_EQ(d.distance < 0, ref < 0) << "box " << &box - boxes.data() << " point " << k;
      EXPECT_LE(std::abs(d.distance), std::abs(ref) + 1e-5) << "box " << &box - boxes.data() << " point " << k;
      EXPECT_GE(std::abs(d.distance), std::abs(ref) - cell - 1e-5) << "box " << &box - boxes.data() << " point " << k;
      worst = std::max(worst, std::abs(d.distance - ref));
      inside += ref < 0;
      EXPECT_NEAR(norm(d.gradient), 1.0, 1e-5);
    }
  EXPECT_GT(inside, 20);
  RecordProperty("max_abs_difference_m", std::to_string(worst));
}

TEST(Mbm, GoalPoseIsForwardKinematicsOfGoalConfiguration) {
  const Robot& r = test::panda();
  double worst_pos = 0, worst_rot = 0;
  for (const MbmProblem& p : test::mbm()) {
    if (p.goal_ik.empty()) continue;
    float q[7];
    for (int j = 0; j < 7; ++j) q[j] = static_cast<float>(p.goal_ik[0][j]);
    Transform poses[kMaxPoseSlots];
    fk_frames(r.model, q, poses);
    const Transform goal = goal_transform(p);
    for (int k = 0; k < 3; ++k) worst_pos = std::max(worst_pos, double(std::abs(poses[7].t[k] - goal.t[k])));
    for (int k = 0; k < 9; ++k) worst_rot = std::max(worst_rot, double(std::abs(poses[7].r[k] - goal.r[k])));
  }
  RecordProperty("goal_position_max_error_m", std::to_string(worst_pos));
  EXPECT_LT(worst_pos, 1e-4);
  EXPECT_LT(worst_rot, 1e-3);
}

}  // namespace
}  // namespace vapr::planner
