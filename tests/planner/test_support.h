// Shared helpers of the planner tests: the Panda and the MotionBenchMaker set from data/
// (loaded once), random joint batches, and an independent double-precision reference of the
// robot and the costs, written from the URDF and the sphere file with Eigen 4x4 matrices and
// sharing no code with the kernels.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "vapr/planner/robot.h"
#include "vapr/planner/world.h"
#include "tests/planner/planner_data.h"
#include "vapr/core/data_dir.h"

namespace vapr::planner::test {

/// Uniform joint values inside the limits (shrunk by `margin`), batch x dof.
inline std::vector<float> random_q(int count, uint32_t seed, double margin = 0.0) {
  std::mt19937 gen(seed);
  const Robot& r = panda();
  std::vector<float> q;
  for (int i = 0; i < count; ++i)
    for (int j = 0; j < r.dof(); ++j)
      q.push_back(
          static_cast<float>(std::uniform_real_distribution<double>(r.lower[j] + margin, r.upper[j] - margin)(gen)));
  return q;
}

/// The independent reference: URDF chain of 4x4 transforms in double.
class Reference {
 public:
  Reference() {
    const Robot& r = panda();
    for (const UrdfJoint& j : r.urdf_joints) parent_joint_[j.child] = &j;
    const YAML::Node doc = YAML::LoadFile((vapr::data_dir() / "robots/franka/spheres.yaml").string());
    for (const auto& kv : doc["collision_spheres"])
      for (const YAML::Node& s : kv.second)
        spheres_.push_back(
            {kv.first.as<std::string>(),
             Eigen::Vector3d(s["center"][0].as<double>(), s["center"][1].as<double>(), s["center"][2].as<double>()),
             s["radius"].as<double>()});
    for (const auto& kv : doc["self_collision_ignore"])
      for (const YAML::Node& b : kv.second) {
        ignore_.insert({kv.first.as<std::string>(), b.as<std::string>()});
        ignore_.insert({b.as<std::string>(), kv.first.as<std::string>()});
      }
    fingers_ = doc["finger_positions"].as<std::vector<double>>();
  }

  /// World pose of `link` for joint values q (actuated joints in URDF file order).
  Eigen::Matrix4d link_pose(const std::vector<double>& q, const std::string& link) const {
    std::vector<const UrdfJoint*> chain;
    for (std::string l = link; parent_joint_.count(l); l = parent_joint_.at(l)->parent)
      chain.push_back(parent_joint_.at(l));
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) t = t * joint_matrix(**it, q);
    return t;
  }

  struct Sphere {
    std::string link;
    Eigen::Vector3d centre;
    double radius;
  };
  const std::vector<Sphere>& spheres() const { return spheres_; }
  bool ignored(const std::string& a, const std::string& b) const { return a == b || ignore_.count({a, b}); }

  std::vector<Eigen::Vector3d> sphere_centres(const std::vector<double>& q) const {
    std::map<std::string, Eigen::Matrix4d> cache;
    std::vector<Eigen::Vector3d> out;
    for (const Sphere& s : spheres_) {
      if (!cache.count(s.link)) cache[s.link] = link_pose(q, s.link);
      out.push_back((cache[s.link] * s.centre.homogeneous()).head<3>());
    }
    return out;
  }

 private:
  Eigen::Matrix4d joint_matrix(const UrdfJoint& j, const std::vector<double>& q) const {
    Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
    const Eigen::Matrix3d rot =
        (Eigen::AngleAxisd(j.rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(j.rpy[1], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(j.rpy[0], Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    origin.topLeftCorner<3, 3>() = rot;
    origin.topRightCorner<3, 1>() = Eigen::Vector3d(j.xyz[0], j.xyz[1], j.xyz[2]);
    Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d axis(j.axis[0], j.axis[1], j.axis[2]);
    if (j.type == "revolute" || j.type == "continuous") {
      int index = 0;
      for (const UrdfJoint& o : panda().urdf_joints) {
        if (&o == &j) break;
        index += o.type == "revolute" || o.type == "continuous";
      }
      motion.topLeftCorner<3, 3>() = Eigen::AngleAxisd(q[index], axis).toRotationMatrix();
    } else if (j.type == "prismatic") {
      int index = 0;
      for (const UrdfJoint& o : panda().urdf_joints) {
        if (&o == &j) break;
        index += o.type == "prismatic";
      }
      motion.topRightCorner<3, 1>() = axis * fingers_[index];
    }
    return origin * motion;
  }

  std::map<std::string, const UrdfJoint*> parent_joint_;
  std::vector<Sphere> spheres_;
  std::set<std::pair<std::string, std::string>> ignore_;
  std::vector<double> fingers_;
};

inline const Reference& reference() {
  static const Reference ref;
  return ref;
}

inline std::vector<double> to_double(const float* q, int n) { return std::vector<double>(q, q + n); }

}  // namespace vapr::planner::test
