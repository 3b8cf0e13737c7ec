// MotionBenchMaker problems (schema of data/mbm/mb_set.json, see data/mbm/README.md) and the world
// the kernels see: cuboids as oriented boxes, cylinders as their bounding boxes (2r x 2r x h in
// the cylinder's frame, axis z).
//
// Policies (DESIGN.md "Policies the benchmark states"):
// - Grasp target: the obstacle whose every full extent is <= GraspRule::max_extent (10 cm) and
//   whose centre lies within GraspRule::max_distance (6 cm) of the grasp point, the nearest if
//   several. The grasp point is the goal pose moved GraspRule::tcp_offset (10 cm, the URDF's
//   ee_link) along the hand's z axis: the goal is given for panda_hand, whose origin sits 10-14 cm
//   behind the grasped object. On mb_set.json this picks the 7 cm cube in all 100 cage_panda
//   problems (2.8-4.9 cm from the grasp point) and nothing in the other sets. world_boxes() leaves it out
//   when asked, so the gripper may touch it at the goal; success is reported with and without.
// - The sphere buffer and the base link's exclusion live in CollisionParams and RobotOptions.
// Malformed problems raise vapr::ConfigError naming the file, the problem (set[index]) and field.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "vapr/planner/kernels/model.h"

namespace vapr::planner {

struct Obstacle {
  std::string name;
  std::string kind;              ///< "cuboid" or "cylinder"
  std::array<double, 3> dims{};  ///< full extents of the box that stands for it (m)
  std::array<double, 7> pose{};  ///< x y z qw qx qy qz in the world frame (panda_link0)
};

struct MbmProblem {
  std::string set;
  int index = 0;
  std::vector<double> start;
  std::vector<std::vector<double>> goal_ik;
  std::array<double, 3> goal_position{};
  std::array<double, 4> goal_quaternion{1, 0, 0, 0};  ///< wxyz, normalised
  std::string goal_frame;
  double collision_buffer_ik = 0;
  std::vector<Obstacle> obstacles;

  std::string id() const { return set + "[" + std::to_string(index) + "]"; }
  /// A negative collision_buffer_ik is the published set's mark for a problem that CuRobo's
  /// benchmark skips (table_under_pick_panda[74]). vapr's policy: plan it like every other
  /// problem; the planner never reads the value (its own buffers apply) and the FP32 validator
  /// judges the result. `plan-bench --skip-marked` restores the convention.
  bool marked_skip() const { return collision_buffer_ik < 0; }
};

/// All problems of a file, sets in file order (sorted by name), each set in order.
std::vector<MbmProblem> load_mbm(const std::filesystem::path& path);
/// Problems of JSON text; `source` names it in messages.
std::vector<MbmProblem> parse_mbm(std::string_view text, std::string_view source);

struct GraspRule {
  double max_extent = 0.10;
  double max_distance = 0.06;
  double tcp_offset = 0.10;
};

/// Index into problem.obstacles of the grasp target, or -1.
int grasp_target(const MbmProblem& problem, const GraspRule& rule = {});

/// The oriented boxes of a problem, without the grasp target when exclude_grasp_target.
std::vector<Obb> world_boxes(const MbmProblem& problem, bool exclude_grasp_target = false, const GraspRule& rule = {});

/// World pose of the goal (rotation from the quaternion).
Transform goal_transform(const MbmProblem& problem);

/// Rotation matrix (row-major) of a unit quaternion wxyz.
std::array<double, 9> rotation_from_quaternion(const std::array<double, 4>& wxyz);

}  // namespace vapr::planner
