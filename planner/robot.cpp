// Robot loading (robot.h): URDF joints through the small XML reader, spheres through yaml-cpp,
// then the fold into a KinematicModel of actuated joints (in double, stored as float).
#include "vapr/planner/robot.h"

#include "vapr/core/data_dir.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "vapr/planner/xml_reader.h"
#include "vapr/core/error.h"

namespace vapr::planner {
namespace {

struct DTransform {
  std::array<double, 9> r{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> t{0, 0, 0};
};

DTransform dcompose(const DTransform& a, const DTransform& b) {
  DTransform o;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      o.r[3 * i + j] = a.r[3 * i] * b.r[j] + a.r[3 * i + 1] * b.r[3 + j] + a.r[3 * i + 2] * b.r[6 + j];
    o.t[i] = a.r[3 * i] * b.t[0] + a.r[3 * i + 1] * b.t[1] + a.r[3 * i + 2] * b.t[2] + a.t[i];
  }
  return o;
}

DTransform from_xyz_rpy(const double* xyz, const double* rpy) {
  // URDF: R = Rz(yaw) Ry(pitch) Rx(roll).
  const double cr = std::cos(rpy[0]), sr = std::sin(rpy[0]);
  const double cp = std::cos(rpy[1]), sp = std::sin(rpy[1]);
  const double cy = std::cos(rpy[2]), sy = std::sin(rpy[2]);
  DTransform o;
  o.r = {cy * cp,
         cy * sp * sr - sy * cr,
         cy * sp * cr + sy * sr,
         sy * cp,
         sy * sp * sr + cy * cr,
         sy * sp * cr - cy * sr,
         -sp,
         cp * sr,
         cp * cr};
  o.t = {xyz[0], xyz[1], xyz[2]};
  return o;
}

Transform to_float(const DTransform& d) {
  Transform f;
  for (int i = 0; i < 9; ++i) f.r[i] = static_cast<float>(d.r[i]);
  for (int i = 0; i < 3; ++i) f.t[i] = static_cast<float>(d.t[i]);
  return f;
}

std::string read_text(const std::filesystem::path& path, std::string_view what) {
  require_data_file(path, what);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(fmt::format("{}: cannot open {}", path.string(), what));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void parse_triple(const XmlElement& e, std::string_view key, double* out, const std::string& src,
                  std::string_view joint) {
  const std::string* v = e.attribute(key);
  if (v == nullptr) return;
  std::istringstream ss(*v);
  for (int i = 0; i < 3; ++i)
    if (!(ss >> out[i]))
      throw ConfigError(
          fmt::format("{}:{}: joint {}: <{} {}=\"{}\">: expected three numbers", src, e.line, joint, e.name, key, *v));
  std::string rest;
  if (ss >> rest)
    throw ConfigError(
        fmt::format("{}:{}: joint {}: <{} {}=\"{}\">: expected three numbers", src, e.line, joint, e.name, key, *v));
}

double parse_number(const XmlElement& e, std::string_view key, const std::string& src, std::string_view joint) {
  const std::string* v = e.attribute(key);
  if (v == nullptr)
    throw ConfigError(fmt::format("{}:{}: joint {}: <{}> lacks attribute {}", src, e.line, joint, e.name, key));
  try {
    size_t used = 0;
    const double d = std::stod(*v, &used);
    if (used != v->size()) throw std::invalid_argument("trailing text");
    return d;
  } catch (const std::exception&) {
    throw ConfigError(
        fmt::format("{}:{}: joint {}: <{} {}=\"{}\">: expected a number", src, e.line, joint, e.name, key, *v));
  }
}

std::vector<UrdfJoint> parse_urdf(const std::filesystem::path& path, std::string* robot_name,
                                  std::set<std::string>* links) {
  const std::string src = path.string();
  const XmlElement root = parse_xml(read_text(path, "URDF file"), src);
  if (root.name != "robot")
    throw ConfigError(fmt::format("{}:{}: root element is <{}>, expected <robot>", src, root.line, root.name));
  if (const std::string* n = root.attribute("name")) *robot_name = *n;
  std::vector<UrdfJoint> joints;
  for (const XmlElement& e : root.children) {
    if (e.name == "link") {
      const std::string* n = e.attribute("name");
      if (n == nullptr) throw ConfigError(fmt::format("{}:{}: <link> without a name", src, e.line));
      links->insert(*n);
      continue;
    }
    if (e.name != "joint") continue;
    UrdfJoint j;
    const std::string* n = e.attribute("name");
    const std::string* t = e.attribute("type");
    if (n == nullptr) throw ConfigError(fmt::format("{}:{}: <joint> without a name", src, e.line));
    j.name = *n;
    if (t == nullptr) throw ConfigError(fmt::format("{}:{}: joint {} has no type", src, e.line, j.name));
    j.type = *t;
    if (j.type != "revolute" && j.type != "continuous" && j.type != "prismatic" && j.type != "fixed")
      throw ConfigError(
          fmt::format("{}:{}: joint {}: type \"{}\" not supported (revolute, continuous, prismatic, fixed)", src,
                      e.line, j.name, j.type));
    const XmlElement* parent = e.child("parent");
    const XmlElement* child = e.child("child");
    if (parent == nullptr || parent->attribute("link") == nullptr)
      throw ConfigError(fmt::format("{}:{}: joint {} has no <parent link=...>", src, e.line, j.name));
    if (child == nullptr || child->attribute("link") == nullptr)
      throw ConfigError(fmt::format("{}:{}: joint {} has no <child link=...>", src, e.line, j.name));
    j.parent = *parent->attribute("link");
    j.child = *child->attribute("link");
    if (const XmlElement* o = e.child("origin")) {
      parse_triple(*o, "xyz", j.xyz, src, j.name);
      parse_triple(*o, "rpy", j.rpy, src, j.name);
    }
    if (const XmlElement* a = e.child("axis")) parse_triple(*a, "xyz", j.axis, src, j.name);
    if (j.type != "fixed") {
      const double len = std::sqrt(j.axis[0] * j.axis[0] + j.axis[1] * j.axis[1] + j.axis[2] * j.axis[2]);
      if (!(len > 1e-9)) throw ConfigError(fmt::format("{}:{}: joint {}: axis is zero", src, e.line, j.name));
      for (double& v : j.axis) v /= len;
    }
    if (j.type == "revolute" || j.type == "prismatic") {
      const XmlElement* lim = e.child("limit");
      if (lim == nullptr)
        throw ConfigError(fmt::format("{}:{}: joint {} ({}) has no <limit>", src, e.line, j.name, j.type));
      j.lower = parse_number(*lim, "lower", src, j.name);
      j.upper = parse_number(*lim, "upper", src, j.name);
      j.velocity = parse_number(*lim, "velocity", src, j.name);
      if (!(j.lower <= j.upper))
        throw ConfigError(
            fmt::format("{}:{}: joint {}: lower limit {} above upper {}", src, lim->line, j.name, j.lower, j.upper));
    } else if (j.type == "continuous") {
      j.lower = -1e9;
      j.upper = 1e9;
    }
    joints.push_back(j);
  }
  return joints;
}

std::vector<double> yaml_numbers(const YAML::Node& n, const std::string& src, std::string_view key, size_t count) {
  if (!n.IsSequence() || (count != 0 && n.size() != count))
    throw ConfigError(fmt::format("{}:{}: {}: expected a list of {} numbers", src, n.Mark().line + 1, key,
                                  count == 0 ? std::string("") : std::to_string(count)));
  std::vector<double> out;
  for (const YAML::Node& v : n) {
    try {
      out.push_back(v.as<double>());
    } catch (const YAML::Exception&) {
      throw ConfigError(fmt::format("{}:{}: {}: \"{}\" is not a number", src, v.Mark().line + 1, key,
                                    v.IsScalar() ? v.Scalar() : std::string("?")));
    }
  }
  return out;
}

double yaml_number(const YAML::Node& v, const std::string& src, std::string_view key) {
  try {
    if (v.IsScalar()) return v.as<double>();
  } catch (const YAML::Exception&) {}
  throw ConfigError(fmt::format("{}:{}: {}: \"{}\" is not a number", src, v.Mark().line + 1, key,
                                v.IsScalar() ? v.Scalar() : std::string("(not a scalar)")));
}

}  // namespace

int Robot::self_pair_count() const {
  int n = 0;
  for (int i = 0; i < model.spheres; ++i)
    for (int j = i + 1; j < model.spheres; ++j) n += static_cast<int>((model.self_pairs[i] >> j) & 1u);
  return n;
}

void require_data_file(const std::filesystem::path& path, std::string_view what) {
  if (!std::filesystem::exists(path))
    throw ConfigError(
        fmt::format("{} not found: {} (vapr reads the repository's data/, "
                    "or the folder $VAPR_DATA_DIR names)",
                    what, path.string()));
}

Robot load_default_robot(const RobotOptions& options) {
  const auto dir = vapr::data_dir() / "robots" / "franka";
  return load_robot(dir / "franka_panda.urdf", dir / "spheres.yaml", options);
}

Robot load_robot(const std::filesystem::path& urdf, const std::filesystem::path& spheres_path,
                 const RobotOptions& options) {
  Robot robot;
  std::set<std::string> links;
  robot.urdf_joints = parse_urdf(urdf, &robot.name, &links);
  const std::string usrc = urdf.string();

  // Tree: each link has at most one parent joint.
  std::map<std::string, const UrdfJoint*> parent_of;
  std::map<std::string, std::vector<const UrdfJoint*>> children_of;
  for (const UrdfJoint& j : robot.urdf_joints) {
    if (!links.count(j.parent))
      throw ConfigError(fmt::format("{}: joint {}: parent link {} is not defined", usrc, j.name, j.parent));
    if (!links.count(j.child))
      throw ConfigError(fmt::format("{}: joint {}: child link {} is not defined", usrc, j.name, j.child));
    if (!parent_of.emplace(j.child, &j).second)
      throw ConfigError(fmt::format("{}: link {} has two parent joints", usrc, j.child));
    children_of[j.parent].push_back(&j);
  }
  std::string base = options.base_link;
  if (base.empty()) {
    for (const std::string& l : links)
      if (!parent_of.count(l)) {
        if (!base.empty()) throw ConfigError(fmt::format("{}: more than one root link ({}, {})", usrc, base, l));
        base = l;
      }
    if (base.empty()) throw ConfigError(fmt::format("{}: no root link (the joints form a cycle)", usrc));
  } else if (!links.count(base)) {
    throw ConfigError(fmt::format("{}: base link {} is not defined", usrc, base));
  }
  robot.base_link = base;
  robot.ee_link = options.ee_link;

  // Sphere file.
  const std::string ssrc = spheres_path.string();
  require_data_file(spheres_path, "sphere file");
  YAML::Node doc;
  try {
    doc = YAML::LoadFile(ssrc);
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}: {}", ssrc, e.mark.line + 1, e.msg));
  }
  if (!doc.IsMap()) throw ConfigError(fmt::format("{}: expected a mapping at the top level", ssrc));
  static const std::set<std::string> kKeys = {"collision_spheres", "self_collision_ignore", "retract_config",
                                              "finger_positions",  "acceleration_limits",   "jerk_limit"};
  for (const auto& kv : doc) {
    const std::string key = kv.first.as<std::string>();
    if (!kKeys.count(key))
      throw ConfigError(fmt::format("{}:{}: unknown key \"{}\"", ssrc, kv.first.Mark().line + 1, key));
  }
  int prismatic = 0;
  for (const UrdfJoint& j : robot.urdf_joints) prismatic += j.type == "prismatic";
  if (doc["finger_positions"])
    robot.finger_positions = yaml_numbers(doc["finger_positions"], ssrc, "finger_positions", prismatic);
  else
    robot.finger_positions.assign(prismatic, 0.0);

  // Fold the tree from the base: anchor = nearest actuated joint above, T = anchor frame -> link.
  struct LinkPlace {
    int anchor = -1;
    DTransform t;
  };
  std::map<std::string, LinkPlace> place;
  std::vector<DTransform> fixed;
  std::vector<std::string> order = {base};
  place[base] = {};
  int prismatic_index = 0;
  std::map<const UrdfJoint*, double> prismatic_value;
  for (const UrdfJoint& j : robot.urdf_joints)
    if (j.type == "prismatic") prismatic_value[&j] = robot.finger_positions[prismatic_index++];
  KinematicModel& m = robot.model;
  for (size_t k = 0; k < order.size(); ++k) {
    const std::string link = order[k];
    const LinkPlace here = place[link];
    for (const UrdfJoint* j : children_of[link]) {
      const DTransform origin = dcompose(here.t, from_xyz_rpy(j->xyz, j->rpy));
      LinkPlace child;
      if (j->type == "revolute" || j->type == "continuous") {
        if (m.dof >= kMaxDof) throw ConfigError(fmt::format("{}: more than {} actuated joints", usrc, kMaxDof));
        const int d = m.dof++;
        m.parent[d] = here.anchor;
        m.fixed[d] = to_float(origin);
        m.axis[d] = {static_cast<float>(j->axis[0]), static_cast<float>(j->axis[1]), static_cast<float>(j->axis[2])};
        m.lower[d] = static_cast<float>(j->lower);
        m.upper[d] = static_cast<float>(j->upper);
        robot.joint_names.push_back(j->name);
        robot.lower.push_back(j->lower);
        robot.upper.push_back(j->upper);
        robot.velocity.push_back(j->velocity);
        child.anchor = d;
      } else {
        child.anchor = here.anchor;
        child.t = origin;
        if (j->type == "prismatic") {
          const double v = prismatic_value[j];
          DTransform slide;
          slide.t = {j->axis[0] * v, j->axis[1] * v, j->axis[2] * v};
          child.t = dcompose(origin, slide);
        }
      }
      place[j->child] = child;
      order.push_back(j->child);
    }
  }
  for (int d = 0; d < m.dof; ++d) {
    m.descendants[d] = 0;
    for (int k = 0; k < m.dof; ++k)
      for (int a = k; a >= 0; a = m.parent[a])
        if (a == d) m.descendants[d] |= 1u << k;
  }
  if (!place.count(options.ee_link))
    throw ConfigError(fmt::format("{}: end-effector link {} is not below base link {}", usrc, options.ee_link, base));
  m.ee_parent = place[options.ee_link].anchor;
  m.ee_offset = to_float(place[options.ee_link].t);

  const YAML::Node spheres = doc["collision_spheres"];
  if (!spheres || !spheres.IsMap())
    throw ConfigError(fmt::format("{}: collision_spheres: required, a mapping of link to sphere list", ssrc));
  for (const auto& kv : spheres) {
    const std::string link = kv.first.as<std::string>();
    const int line = kv.first.Mark().line + 1;
    if (!place.count(link))
      throw ConfigError(
          fmt::format("{}:{}: collision_spheres: link {} is not in {} below {}", ssrc, line, link, usrc, base));
    if (!kv.second.IsSequence())
      throw ConfigError(fmt::format("{}:{}: collision_spheres.{}: expected a list", ssrc, line, link));
    for (const YAML::Node& s : kv.second) {
      const std::string key = fmt::format("collision_spheres.{}[{}]", link, robot.sphere_links.size());
      if (!s.IsMap() || !s["center"] || !s["radius"])
        throw ConfigError(
            fmt::format("{}:{}: {}: expected {{center: [x, y, z], radius: r}}", ssrc, s.Mark().line + 1, key));
      const std::vector<double> c = yaml_numbers(s["center"], ssrc, key + ".center", 3);
      const double r = yaml_number(s["radius"], ssrc, key + ".radius");
      if (!(r >= 0))
        throw ConfigError(fmt::format("{}:{}: {}.radius: {} is negative", ssrc, s.Mark().line + 1, key, r));
      if (m.spheres >= kMaxSpheres) throw ConfigError(fmt::format("{}: more than {} spheres", ssrc, kMaxSpheres));
      const LinkPlace& lp = place[link];
      DTransform local;
      local.t = {c[0], c[1], c[2]};
      const DTransform at = dcompose(lp.t, local);
      const int i = m.spheres++;
      m.sphere_anchor[i] = lp.anchor;
      for (int k = 0; k < 3; ++k) m.sphere_local[i][k] = static_cast<float>(at.t[k]);
      m.sphere_local[i][3] = static_cast<float>(r);
      robot.sphere_links.push_back(link);
    }
  }
  if (m.spheres == 0) throw ConfigError(fmt::format("{}: collision_spheres: no spheres", ssrc));

  std::set<std::pair<std::string, std::string>> ignore;
  if (const YAML::Node ig = doc["self_collision_ignore"]) {
    if (!ig.IsMap()) throw ConfigError(fmt::format("{}: self_collision_ignore: expected a mapping", ssrc));
    for (const auto& kv : ig) {
      const std::string a = kv.first.as<std::string>();
      if (!links.count(a))
        throw ConfigError(
            fmt::format("{}:{}: self_collision_ignore: unknown link {}", ssrc, kv.first.Mark().line + 1, a));
      if (!kv.second.IsSequence())
        throw ConfigError(fmt::format("{}:{}: self_collision_ignore.{}: expected a list of links", ssrc,
                                      kv.first.Mark().line + 1, a));
      for (const YAML::Node& bn : kv.second) {
        const std::string b = bn.as<std::string>();
        if (!links.count(b))
          throw ConfigError(
              fmt::format("{}:{}: self_collision_ignore.{}: unknown link {}", ssrc, bn.Mark().line + 1, a, b));
        ignore.insert({a, b});
        ignore.insert({b, a});
        robot.ignore_pairs.push_back({a, b});
      }
    }
  }
  for (int i = 0; i < m.spheres; ++i) {
    m.self_pairs[i] = 0;
    for (int j = 0; j < m.spheres; ++j) {
      const std::string& a = robot.sphere_links[i];
      const std::string& b = robot.sphere_links[j];
      if (a != b && !ignore.count({a, b})) m.self_pairs[i] |= uint64_t{1} << j;
    }
    const bool on_base = m.sphere_anchor[i] < 0;
    if (!(on_base && options.exclude_base_spheres)) m.world_spheres |= uint64_t{1} << i;
  }

  const size_t dof = static_cast<size_t>(m.dof);
  if (doc["retract_config"])
    robot.retract = yaml_numbers(doc["retract_config"], ssrc, "retract_config", dof);
  else
    robot.retract.assign(dof, 0.0);
  for (size_t d = 0; d < dof; ++d)
    if (robot.retract[d] < robot.lower[d] || robot.retract[d] > robot.upper[d])
      throw ConfigError(fmt::format("{}: retract_config[{}] = {} is outside the limits of {} [{}, {}]", ssrc, d,
                                    robot.retract[d], robot.joint_names[d], robot.lower[d], robot.upper[d]));
  if (doc["acceleration_limits"])
    robot.acceleration = yaml_numbers(doc["acceleration_limits"], ssrc, "acceleration_limits", dof);
  if (doc["jerk_limit"]) robot.jerk = yaml_number(doc["jerk_limit"], ssrc, "jerk_limit");
  return robot;
}

}  // namespace vapr::planner
