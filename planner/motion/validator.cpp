// The independent validator (validator.h): Eigen FK in double, its own sphere-file reading,
// brute-force sphere-box distances.
#include "vapr/planner/motion/validator.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <functional>
#include <set>

#include "vapr/core/error.h"

namespace vapr::planner::motion {

Validator::Validator(const Robot& robot, const std::filesystem::path& sphere_file) : robot_(robot) {
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(sphere_file.string());
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}: validator cannot read the sphere file: {}", sphere_file.string(), e.what()));
  }
  // Links moved by some actuated joint: walk each link's chain to the root.
  std::map<std::string, const UrdfJoint*> parent_joint;
  for (const UrdfJoint& j : robot.urdf_joints) parent_joint[j.child] = &j;
  auto moving = [&](std::string link) {
    while (parent_joint.count(link)) {
      const UrdfJoint* j = parent_joint.at(link);
      if (j->type == "revolute" || j->type == "continuous") return true;
      link = j->parent;
    }
    return false;
  };
  if (!doc["collision_spheres"])
    throw ConfigError(fmt::format("{}: validator: no collision_spheres", sphere_file.string()));
  for (const auto& kv : doc["collision_spheres"])
    for (const YAML::Node& s : kv.second) {
      const std::string link = kv.first.as<std::string>();
      spheres_.push_back(
          {link, Eigen::Vector3d(s["center"][0].as<double>(), s["center"][1].as<double>(), s["center"][2].as<double>()),
           s["radius"].as<double>(), moving(link)});
    }
  std::set<std::pair<std::string, std::string>> ignore;
  if (doc["self_collision_ignore"])
    for (const auto& kv : doc["self_collision_ignore"])
      for (const YAML::Node& b : kv.second) {
        ignore.insert({kv.first.as<std::string>(), b.as<std::string>()});
        ignore.insert({b.as<std::string>(), kv.first.as<std::string>()});
      }
  for (size_t i = 0; i < spheres_.size(); ++i)
    for (size_t k = i + 1; k < spheres_.size(); ++k)
      if (spheres_[i].link != spheres_[k].link && !ignore.count({spheres_[i].link, spheres_[k].link}))
        self_pairs_.push_back({static_cast<int>(i), static_cast<int>(k)});
}

std::map<std::string, Eigen::Matrix4d> Validator::link_poses(const std::vector<double>& q) const {
  // Joint values: actuated joints in URDF file order, prismatic ones at finger_positions.
  std::map<std::string, Eigen::Matrix4d> joint_motion;
  std::map<std::string, const UrdfJoint*> parent_joint;
  int revolute = 0, prismatic = 0;
  for (const UrdfJoint& j : robot_.urdf_joints) {
    parent_joint[j.child] = &j;
    Eigen::Matrix4d origin = Eigen::Matrix4d::Identity();
    origin.topLeftCorner<3, 3>() =
        (Eigen::AngleAxisd(j.rpy[2], Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(j.rpy[1], Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(j.rpy[0], Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    origin.topRightCorner<3, 1>() = Eigen::Vector3d(j.xyz[0], j.xyz[1], j.xyz[2]);
    Eigen::Matrix4d motion = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d axis = Eigen::Vector3d(j.axis[0], j.axis[1], j.axis[2]).normalized();
    if (j.type == "revolute" || j.type == "continuous") {
      motion.topLeftCorner<3, 3>() = Eigen::AngleAxisd(q.at(revolute++), axis).toRotationMatrix();
    } else if (j.type == "prismatic") {
      const double v =
          prismatic < static_cast<int>(robot_.finger_positions.size()) ? robot_.finger_positions[prismatic] : 0.0;
      ++prismatic;
      motion.topRightCorner<3, 1>() = axis * v;
    }
    joint_motion[j.child] = origin * motion;
  }
  std::map<std::string, Eigen::Matrix4d> out;
  std::function<Eigen::Matrix4d(const std::string&)> pose = [&](const std::string& link) -> Eigen::Matrix4d {
    if (auto it = out.find(link); it != out.end()) return it->second;
    Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
    if (auto pj = parent_joint.find(link); pj != parent_joint.end())
      t = pose(pj->second->parent) * joint_motion.at(link);
    out[link] = t;
    return t;
  };
  for (const Sphere& s : spheres_) pose(s.link);
  pose(robot_.ee_link);
  return out;
}

Eigen::Matrix4d Validator::hand_pose(const std::vector<double>& q) const { return link_poses(q).at(robot_.ee_link); }

double Validator::penetration(const std::vector<double>& q, const std::vector<Eigen::Matrix4d>& box_from_world,
                              const std::vector<Eigen::Vector3d>& half, double buffer, bool* self_collision) const {
  const std::map<std::string, Eigen::Matrix4d> poses = link_poses(q);
  std::vector<Eigen::Vector3d> c;
  for (const Sphere& s : spheres_) c.push_back((poses.at(s.link) * s.centre.homogeneous()).head<3>());
  double worst = -INFINITY;
  for (size_t i = 0; i < spheres_.size(); ++i) {
    if (!spheres_[i].moving) continue;
    for (size_t b = 0; b < half.size(); ++b) {
      const Eigen::Vector3d l = (box_from_world[b] * c[i].homogeneous()).head<3>();
      const Eigen::Vector3d d = l.cwiseAbs() - half[b];
      const double dist = d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
      worst = std::max(worst, spheres_[i].radius + buffer - dist);
    }
  }
  *self_collision = false;
  for (const auto& [i, k] : self_pairs_)
    if ((c[i] - c[k]).norm() < spheres_[i].radius + spheres_[k].radius) *self_collision = true;
  return worst;
}

Verdict Validator::check(const MbmProblem& problem, const std::vector<std::vector<double>>& traj, double dt,
                         const ValidatorOptions& o) const {
  Verdict v;
  const size_t dof = robot_.lower.size();
  auto fail = [&](std::string why) {
    v.success = false;
    v.reason = std::move(why);
    return v;
  };
  if (traj.empty()) return fail("empty trajectory");
  for (const auto& w : traj)
    if (w.size() != dof) return fail("waypoint of wrong size");
  for (size_t j = 0; j < dof; ++j)
    if (std::fabs(traj[0][j] - problem.start.at(j)) > 1e-5)
      return fail(fmt::format("does not start at the start (joint {})", j));
  for (size_t h = 0; h < traj.size(); ++h)
    for (size_t j = 0; j < dof; ++j)
      if (traj[h][j] < robot_.lower[j] - o.limit_tolerance || traj[h][j] > robot_.upper[j] + o.limit_tolerance)
        return fail(fmt::format("waypoint {} joint {} = {:.5f} outside [{:.4f}, {:.4f}]", h, j, traj[h][j],
                                robot_.lower[j], robot_.upper[j]));
  // Rest-to-rest derivatives with the time step.
  if (traj.size() > 1) {
    if (!(dt > 0)) return fail("time step not positive");
    const int H = static_cast<int>(traj.size());
    auto P = [&](int p, size_t j) { return traj[std::clamp(p - 2, 0, H - 1)][j]; };
    for (size_t j = 0; j < dof; ++j) {
      const double amax = robot_.acceleration.empty() ? INFINITY : robot_.acceleration[j];
      const double jmax = robot_.jerk > 0 ? robot_.jerk : INFINITY;
      for (int k = 0; k + 1 <= H + 3; ++k) {
        const double vel = (P(k + 1, j) - P(k, j)) / dt;
        if (std::fabs(vel) > robot_.velocity[j] * (1 + 1e-6))
          return fail(fmt::format("velocity of joint {} {:.3f} rad/s", j, vel));
        if (k + 2 <= H + 3) {
          const double acc = (P(k + 2, j) - 2 * P(k + 1, j) + P(k, j)) / (dt * dt);
          if (std::fabs(acc) > amax * (1 + 1e-6)) return fail(fmt::format("acceleration of joint {} {:.3f}", j, acc));
        }
        if (k + 3 <= H + 3) {
          const double jerk = (P(k + 3, j) - 3 * P(k + 2, j) + 3 * P(k + 1, j) - P(k, j)) / (dt * dt * dt);
          if (std::fabs(jerk) > jmax * (1 + 1e-6)) return fail(fmt::format("jerk of joint {} {:.1f}", j, jerk));
        }
      }
    }
  }
  // Goal error.
  const Eigen::Matrix4d hand = hand_pose(traj.back());
  const Eigen::Vector3d gp(problem.goal_position[0], problem.goal_position[1], problem.goal_position[2]);
  const Eigen::Quaterniond gq(problem.goal_quaternion[0], problem.goal_quaternion[1], problem.goal_quaternion[2],
                              problem.goal_quaternion[3]);
  v.position_error = (hand.topRightCorner<3, 1>() - gp).norm();
  const Eigen::Matrix3d rel = gq.normalized().toRotationMatrix().transpose() * hand.topLeftCorner<3, 3>();
  v.rotation_error = std::acos(std::clamp((rel.trace() - 1) / 2, -1.0, 1.0));
  // Obstacles.
  const int target = o.exclude_grasp_target ? grasp_target(problem, o.grasp) : -1;
  std::vector<Eigen::Matrix4d> box_from_world;
  std::vector<Eigen::Vector3d> half;
  for (size_t i = 0; i < problem.obstacles.size(); ++i) {
    if (static_cast<int>(i) == target) continue;
    const Obstacle& ob = problem.obstacles[i];
    Eigen::Matrix4d w = Eigen::Matrix4d::Identity();
    w.topLeftCorner<3, 3>() =
        Eigen::Quaterniond(ob.pose[3], ob.pose[4], ob.pose[5], ob.pose[6]).normalized().toRotationMatrix();
    w.topRightCorner<3, 1>() = Eigen::Vector3d(ob.pose[0], ob.pose[1], ob.pose[2]);
    box_from_world.push_back(w.inverse());
    half.push_back(Eigen::Vector3d(ob.dims[0], ob.dims[1], ob.dims[2]) / 2);
  }
  double worst = -INFINITY;
  for (size_t h = 0; h < traj.size(); ++h) {
    double span = 0;
    if (h + 1 < traj.size())
      for (size_t j = 0; j < dof; ++j) span = std::max(span, std::fabs(traj[h + 1][j] - traj[h][j]));
    const int pieces = h + 1 < traj.size() ? std::max(1, static_cast<int>(std::ceil(span / o.step - 1e-9))) : 1;
    for (int k = 0; k < pieces; ++k) {
      std::vector<double> q(dof);
      const double t = static_cast<double>(k) / pieces;
      for (size_t j = 0; j < dof; ++j)
        q[j] = h + 1 < traj.size() ? traj[h][j] + t * (traj[h + 1][j] - traj[h][j]) : traj[h][j];
      bool self = false;
      const double pen = penetration(q, box_from_world, half, o.sphere_buffer, &self);
      ++v.configurations;
      worst = std::max(worst, pen);
      if (self) {
        v.min_clearance = -worst;
        return fail(fmt::format("self-collision at waypoint {} + {}/{}", h, k, pieces));
      }
      if (pen > 0) {
        v.min_clearance = -worst;
        return fail(fmt::format("collision ({:.1f} mm) at waypoint {} + {}/{}", pen * 1e3, h, k, pieces));
      }
    }
  }
  v.min_clearance = -worst;
  if (v.position_error > o.position_tolerance)
    return fail(fmt::format("position error {:.2f} mm", v.position_error * 1e3));
  if (v.rotation_error > o.rotation_tolerance) return fail(fmt::format("rotation error {:.4f} rad", v.rotation_error));
  v.success = true;
  return v;
}

}  // namespace vapr::planner::motion
