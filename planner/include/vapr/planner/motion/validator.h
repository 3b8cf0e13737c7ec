// The independent judge of a planned trajectory (DESIGN.md "The planner is real"). It shares
// no code with the optimiser's costs or kernels: its own forward kinematics in double with
// Eigen 4x4 transforms straight from the URDF joints, its own reading of the sphere file,
// brute-force sphere-box distances against the problem's obstacles, and its own limits and
// goal error. A trajectory succeeds when
//   - it starts at the problem's start (1e-5 rad),
//   - every waypoint is within the joint position limits (within limit_tolerance: a start or goal
//     exactly on a limit, stored in float, lands up to half a float ulp, 2.4e-7 rad, past it; the
//     robot is there), and with the time step dt the
//     rest-to-rest velocities, accelerations and jerks (the padded differences of
//     smoothness.h, recomputed here) are within the robot's limits,
//   - the last waypoint's hand is within position_tolerance (m) and rotation_tolerance
//     (geodesic angle, rad) of the goal pose,
//   - every configuration at most `step` rad of joint motion apart along the linearly
//     interpolated path is collision-free: no sphere (radius + sphere_buffer) reaches into an
//     obstacle box (cylinders as their bounding boxes, as the world is built), spheres on
//     links no joint moves (the fixed base) left out, and no two spheres of a checked link
//     pair (not in self_collision_ignore, not the same link) overlap.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "vapr/planner/robot.h"
#include "vapr/planner/world.h"

namespace vapr::planner::motion {

struct ValidatorOptions {
  double sphere_buffer = 0.0;
  double position_tolerance = 0.005;
  double rotation_tolerance = 0.05;
  double step = 0.01;
  double limit_tolerance = 1e-6;      ///< rad a waypoint may lie past a joint limit (float rounding)
  bool exclude_grasp_target = false;  ///< the grasp-target rule: the grasped object is not an obstacle
  GraspRule grasp;
};

struct Verdict {
  bool success = false;
  std::string reason;         ///< first failed check ("" on success)
  double position_error = 0;  ///< m, last waypoint
  double rotation_error = 0;  ///< rad
  double min_clearance = 0;   ///< m, smallest sphere-box distance minus radius (negative: penetration)
  long configurations = 0;    ///< configurations checked along the path
};

class Validator {
 public:
  /// `robot` gives the URDF joints and limits; the spheres are read again from `sphere_file`.
  Validator(const Robot& robot, const std::filesystem::path& sphere_file);

  Verdict check(const MbmProblem& problem, const std::vector<std::vector<double>>& trajectory, double dt,
                const ValidatorOptions& options) const;

  /// Hand pose (ee_link) at joint values q, for tests.
  Eigen::Matrix4d hand_pose(const std::vector<double>& q) const;
  /// Collision test of one configuration: penetration depth of the worst sphere (<= 0: free).
  double penetration(const std::vector<double>& q, const std::vector<Eigen::Matrix4d>& box_from_world,
                     const std::vector<Eigen::Vector3d>& half, double buffer, bool* self_collision) const;

 private:
  std::map<std::string, Eigen::Matrix4d> link_poses(const std::vector<double>& q) const;

  struct Sphere {
    std::string link;
    Eigen::Vector3d centre;
    double radius;
    bool moving;
  };
  const Robot& robot_;
  std::vector<Sphere> spheres_;
  std::vector<std::pair<int, int>> self_pairs_;
};

}  // namespace vapr::planner::motion
