// MotionBenchMaker loader and world construction (world.h), with nlohmann/json.
#include "vapr/planner/world.h"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "vapr/planner/robot.h"
#include "vapr/core/document.h"
#include "vapr/core/error.h"

namespace vapr::planner {
namespace {

using nlohmann::json;

struct Where {
  std::string_view source;
  std::string problem;
  [[noreturn]] void fail(std::string_view field, std::string_view what) const {
    throw ConfigError(fmt::format("{}: problem {}: field {}: {}", source, problem, field, what));
  }
};

std::vector<double> numbers(const json& j, const Where& w, std::string_view field, size_t count) {
  if (!j.is_array() || (count != 0 && j.size() != count))
    w.fail(field, fmt::format("expected a list of {} numbers", count));
  std::vector<double> out;
  for (const json& v : j) {
    if (!v.is_number()) w.fail(field, fmt::format("{} is not a number", v.dump()));
    const double d = v.get<double>();
    if (!std::isfinite(d)) w.fail(field, "non-finite number");
    out.push_back(d);
  }
  return out;
}

const json& required(const json& obj, std::string_view key, const Where& w, std::string_view field) {
  const auto it = obj.find(std::string(key));
  if (it == obj.end()) w.fail(field, "missing");
  return *it;
}

std::array<double, 4> unit_quaternion(std::vector<double> q, const Where& w, std::string_view field) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 1e-6)) w.fail(field, "quaternion has zero length");
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

MbmProblem parse_problem(const json& p, const std::string& set, int index, std::string_view source) {
  MbmProblem out;
  out.set = set;
  out.index = index;
  const Where w{source, out.id()};
  if (!p.is_object()) w.fail("(problem)", "expected an object");
  out.start = numbers(required(p, "start", w, "start"), w, "start", 7);
  const json& goal_ik = required(p, "goal_ik", w, "goal_ik");
  if (!goal_ik.is_array()) w.fail("goal_ik", "expected a list of joint configurations");
  for (size_t i = 0; i < goal_ik.size(); ++i)
    out.goal_ik.push_back(numbers(goal_ik[i], w, fmt::format("goal_ik[{}]", i), 7));
  const json& goal = required(p, "goal_pose", w, "goal_pose");
  if (!goal.is_object()) w.fail("goal_pose", "expected an object");
  const std::vector<double> pos =
      numbers(required(goal, "position_xyz", w, "goal_pose.position_xyz"), w, "goal_pose.position_xyz", 3);
  out.goal_position = {pos[0], pos[1], pos[2]};
  out.goal_quaternion = unit_quaternion(
      numbers(required(goal, "quaternion_wxyz", w, "goal_pose.quaternion_wxyz"), w, "goal_pose.quaternion_wxyz", 4), w,
      "goal_pose.quaternion_wxyz");
  if (const auto f = goal.find("frame"); f != goal.end()) {
    if (!f->is_string()) w.fail("goal_pose.frame", "expected a link name");
    out.goal_frame = f->get<std::string>();
  }
  if (const auto b = p.find("collision_buffer_ik"); b != p.end()) {
    if (!b->is_number()) w.fail("collision_buffer_ik", "expected a number");
    out.collision_buffer_ik = b->get<double>();
  }
  const json& obstacles = required(p, "obstacles", w, "obstacles");
  if (!obstacles.is_object()) w.fail("obstacles", "expected an object of cuboid and cylinder");
  for (const auto& [kind, group] : obstacles.items()) {
    const std::string gfield = "obstacles." + kind;
    if (kind != "cuboid" && kind != "cylinder") w.fail(gfield, "unknown obstacle kind (cuboid, cylinder)");
    if (!group.is_object()) w.fail(gfield, "expected an object of named obstacles");
    for (const auto& [name, o] : group.items()) {
      const std::string field = gfield + "." + name;
      if (!o.is_object()) w.fail(field, "expected an object");
      Obstacle ob;
      ob.name = name;
      ob.kind = kind;
      const std::vector<double> pose = numbers(required(o, "pose", w, field + ".pose"), w, field + ".pose", 7);
      const std::array<double, 4> q = unit_quaternion({pose[3], pose[4], pose[5], pose[6]}, w, field + ".pose");
      ob.pose = {pose[0], pose[1], pose[2], q[0], q[1], q[2], q[3]};
      if (kind == "cuboid") {
        const std::vector<double> d = numbers(required(o, "dims", w, field + ".dims"), w, field + ".dims", 3);
        for (double v : d)
          if (!(v >= 0)) w.fail(field + ".dims", fmt::format("extent {} is negative", v));
        ob.dims = {d[0], d[1], d[2]};
      } else {
        const json& hj = required(o, "height", w, field + ".height");
        const json& rj = required(o, "radius", w, field + ".radius");
        if (!hj.is_number() || !(hj.get<double>() >= 0)) w.fail(field + ".height", "expected a number >= 0");
        if (!rj.is_number() || !(rj.get<double>() >= 0)) w.fail(field + ".radius", "expected a number >= 0");
        const double r = rj.get<double>();
        ob.dims = {2 * r, 2 * r, hj.get<double>()};
      }
      out.obstacles.push_back(ob);
    }
  }
  return out;
}

}  // namespace

std::vector<MbmProblem> parse_mbm(std::string_view text, std::string_view source) {
  const json doc = vapr::parse_json(text, source);
  if (!doc.is_object()) throw ConfigError(fmt::format("{}: expected an object of problem sets", source));
  std::vector<MbmProblem> out;
  for (const auto& [set, problems] : doc.items()) {
    if (!problems.is_array()) throw ConfigError(fmt::format("{}: set {}: expected a list of problems", source, set));
    for (size_t i = 0; i < problems.size(); ++i)
      out.push_back(parse_problem(problems[i], set, static_cast<int>(i), source));
  }
  return out;
}

std::vector<MbmProblem> load_mbm(const std::filesystem::path& path) {
  require_data_file(path, "MotionBenchMaker problem file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_mbm(ss.str(), path.string());
}

std::array<double, 9> rotation_from_quaternion(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

int grasp_target(const MbmProblem& problem, const GraspRule& rule) {
  int best = -1;
  double best_d = rule.max_distance;
  const std::array<double, 9> r = rotation_from_quaternion(problem.goal_quaternion);
  const double gx = problem.goal_position[0] + r[2] * rule.tcp_offset;
  const double gy = problem.goal_position[1] + r[5] * rule.tcp_offset;
  const double gz = problem.goal_position[2] + r[8] * rule.tcp_offset;
  for (size_t i = 0; i < problem.obstacles.size(); ++i) {
    const Obstacle& o = problem.obstacles[i];
    if (o.dims[0] > rule.max_extent || o.dims[1] > rule.max_extent || o.dims[2] > rule.max_extent) continue;
    const double dx = o.pose[0] - gx, dy = o.pose[1] - gy, dz = o.pose[2] - gz;
    const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

std::vector<Obb> world_boxes(const MbmProblem& problem, bool exclude_grasp_target, const GraspRule& rule) {
  const int target = exclude_grasp_target ? grasp_target(problem, rule) : -1;
  std::vector<Obb> out;
  for (size_t i = 0; i < problem.obstacles.size(); ++i) {
    if (static_cast<int>(i) == target) continue;
    const Obstacle& o = problem.obstacles[i];
    Obb box;
    const std::array<double, 9> r = rotation_from_quaternion({o.pose[3], o.pose[4], o.pose[5], o.pose[6]});
    for (int k = 0; k < 9; ++k) box.pose.r[k] = static_cast<float>(r[k]);
    for (int k = 0; k < 3; ++k) box.pose.t[k] = static_cast<float>(o.pose[k]);
    box.half = {static_cast<float>(o.dims[0] / 2), static_cast<float>(o.dims[1] / 2),
                static_cast<float>(o.dims[2] / 2)};
    out.push_back(box);
  }
  if (out.size() > static_cast<size_t>(kMaxObstacles))
    throw ConfigError(
        fmt::format("problem {}: {} obstacles, the kernels take at most {}", problem.id(), out.size(), kMaxObstacles));
  return out;
}

Transform goal_transform(const MbmProblem& problem) {
  Transform t;
  const std::array<double, 9> r = rotation_from_quaternion(problem.goal_quaternion);
  for (int k = 0; k < 9; ++k) t.r[k] = static_cast<float>(r[k]);
  for (int k = 0; k < 3; ++k) t.t[k] = static_cast<float>(problem.goal_position[k]);
  return t;
}

}  // namespace vapr::planner
