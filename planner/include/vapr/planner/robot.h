// The robot the planner moves: kinematics from a URDF, collision spheres and the rest from a
// sphere file (schema of data/robots/franka/spheres.yaml), turned into the KinematicModel
// the kernels read.
//
// Sphere file keys: collision_spheres {link: [{center [3], radius}]} (required),
// self_collision_ignore {link: [links]}, retract_config [dof], finger_positions [one per
// prismatic joint, held fixed], acceleration_limits [dof], jerk_limit. Revolute and continuous
// joints are actuated; prismatic joints are held at finger_positions (the gripper does not move
// during planning); fixed joints fold into their neighbours. Bad files raise vapr::ConfigError
// naming the file, the element or key, and what was expected.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vapr/planner/kernels/model.h"

namespace vapr::planner {

/// One URDF joint as written (for tests and tools); origin is parent link -> joint frame.
struct UrdfJoint {
  std::string name, type, parent, child;
  double xyz[3] = {0, 0, 0}, rpy[3] = {0, 0, 0}, axis[3] = {1, 0, 0};
  double lower = 0, upper = 0, velocity = 0;
};

struct RobotOptions {
  std::string base_link;               ///< empty: the URDF's root link
  std::string ee_link = "panda_hand";  ///< the frame the goal pose is given for
  bool exclude_base_spheres = true;    ///< spheres on links no joint moves skip world collision
};

struct Robot {
  std::string name;
  std::vector<UrdfJoint> urdf_joints;    ///< every joint in file order
  std::vector<std::string> joint_names;  ///< actuated joints, kinematic order
  std::vector<double> lower, upper, velocity, acceleration;
  double jerk = 0;
  std::vector<double> retract;
  std::vector<double> finger_positions;
  std::vector<std::string> sphere_links;  ///< link of each sphere, file order
  std::vector<std::pair<std::string, std::string>> ignore_pairs;
  std::string base_link, ee_link;
  KinematicModel model;

  int dof() const { return model.dof; }
  int spheres() const { return model.spheres; }
  /// Number of sphere pairs checked for self-collision.
  int self_pair_count() const;
};

Robot load_robot(const std::filesystem::path& urdf, const std::filesystem::path& spheres,
                 const RobotOptions& options = {});

/// The Panda of data/robots/franka (vapr::data_dir()); throws ConfigError naming any missing file.
Robot load_default_robot(const RobotOptions& options = {});
/// Throws ConfigError("<what> not found: <path> ...") when `path` does not exist.
void require_data_file(const std::filesystem::path& path, std::string_view what);

}  // namespace vapr::planner
