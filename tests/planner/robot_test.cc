// Robot loading: the Panda's facts, FK against the independent URDF chain of test_support.h,
// and the loader's error messages.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "vapr/planner/kernels/kinematics.h"
#include "vapr/planner/xml_reader.h"
#include "tests/planner/test_support.h"
#include "vapr/core/data_dir.h"
#include "vapr/core/error.h"

namespace vapr::planner {
namespace {

using test::panda;

TEST(Robot, PandaFacts) {
  const Robot& r = panda();
  EXPECT_EQ(r.dof(), 7);
  EXPECT_EQ(r.spheres(), 59);
  ASSERT_EQ(r.joint_names.size(), 7u);
  EXPECT_EQ(r.joint_names[0], "panda_joint1");
  EXPECT_EQ(r.joint_names[6], "panda_joint7");
  EXPECT_DOUBLE_EQ(r.lower[3], -3.0718);
  EXPECT_DOUBLE_EQ(r.upper[3], -0.0698);
  EXPECT_DOUBLE_EQ(r.upper[5], 3.7525);
  EXPECT_DOUBLE_EQ(r.velocity[4], 2.61);
  EXPECT_EQ(r.retract, (std::vector<double>{0.0, -1.3, 0.0, -2.5, 0.0, 1.0, 0.0}));
  EXPECT_EQ(r.acceleration, (std::vector<double>{15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0}));
  EXPECT_DOUBLE_EQ(r.jerk, 500.0);
  EXPECT_EQ(r.base_link, "base_link");
  // The base sphere rides on no joint and is left out of world collision; all others are in.
  EXPECT_EQ(r.model.sphere_anchor[0], -1);
  EXPECT_EQ(r.model.world_spheres, ((uint64_t{1} << 59) - 1) & ~uint64_t{1});
  // Hand and finger spheres hang on joint 7 (index 6); the end effector too.
  EXPECT_EQ(r.model.sphere_anchor[58], 6);
  EXPECT_EQ(r.model.ee_parent, 6);
}

TEST(Robot, SelfCollisionPairsFollowTheIgnoreList) {
  const Robot& r = panda();
  int pairs = 0;
  for (int i = 0; i < r.spheres(); ++i)
    for (int j = 0; j < r.spheres(); ++j) {
      const bool checked = (r.model.self_pairs[i] >> j) & 1u;
      EXPECT_EQ(checked, (r.model.self_pairs[j] >> i) & 1u) << i << "," << j;
      EXPECT_EQ(checked, !test::reference().ignored(r.sphere_links[i], r.sphere_links[j])) << i << "," << j;
      pairs += checked && j > i;
    }
  EXPECT_EQ(pairs, r.self_pair_count());
  EXPECT_GT(pairs, 300);
}

TEST(Robot, ForwardKinematicsMatchesIndependentUrdfChain) {
  const Robot& r = panda();
  const test::Reference& ref = test::reference();
  const std::vector<float> q = test::random_q(50, 7);
  double worst_sphere = 0, worst_ee = 0, worst_rot = 0;
  for (int i = 0; i < 50; ++i) {
    Transform poses[kMaxPoseSlots];
    fk_frames(r.model, &q[i * 7], poses);
    const std::vector<double> qd = test::to_double(&q[i * 7], 7);
    const std::vector<Eigen::Vector3d> centres = ref.sphere_centres(qd);
    for (int s = 0; s < r.spheres(); ++s) {
      const Row4 row = fk_sphere_row(r.model, poses, s);
      worst_sphere = std::max(worst_sphere, (Eigen::Vector3d(row.x, row.y, row.z) - centres[s]).norm());
      EXPECT_FLOAT_EQ(row.w, static_cast<float>(ref.spheres()[s].radius));
    }
    const Eigen::Matrix4d ee = ref.link_pose(qd, "panda_hand");
    const Transform& got = poses[7];
    for (int k = 0; k < 3; ++k) worst_ee = std::max(worst_ee, std::abs(got.t[k] - ee(k, 3)));
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) worst_rot = std::max(worst_rot, std::abs(got.r[3 * a + b] - ee(a, b)));
  }
  RecordProperty("fk_max_sphere_error_m", std::to_string(worst_sphere));
  EXPECT_LT(worst_sphere, 2e-6);
  EXPECT_LT(worst_ee, 2e-6);
  EXPECT_LT(worst_rot, 2e-6);
}

class RobotFiles : public ::testing::Test {
 protected:
  std::filesystem::path dir_ =
      std::filesystem::temp_directory_path() / ("vapr_robot_test_" + std::to_string(::getpid()));
  void SetUp() override { std::filesystem::create_directories(dir_); }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  std::string error_of(const std::filesystem::path& urdf, const std::filesystem::path& spheres) {
    try {
      load_robot(urdf, spheres);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  const std::filesystem::path franka_ = vapr::data_dir() / "robots" / "franka";
};

TEST_F(RobotFiles, MissingFileIsNamed) {
  const std::string msg = error_of(dir_ / "nope.urdf", franka_ / "spheres.yaml");
  EXPECT_NE(msg.find("URDF file not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nope.urdf"), std::string::npos) << msg;
}

TEST_F(RobotFiles, MalformedXmlNamesTheLine) {
  const auto urdf = write("bad.urdf", "<robot name=\"x\">\n  <link name=\"a\">\n</robot>\n");
  const std::string msg = error_of(urdf, franka_ / "spheres.yaml");
  EXPECT_NE(msg.find("bad.urdf:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("</robot> closes <link>"), std::string::npos) << msg;
}

TEST_F(RobotFiles, BadJointNumberIsNamed) {
  const auto urdf = write("num.urdf",
                          "<robot name=\"x\"><link name=\"a\"/><link name=\"b\"/>\n"
                          "<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n"
                          "<origin xyz=\"0 0 zero\"/><axis xyz=\"0 0 1\"/>"
                          "<limit lower=\"-1\" upper=\"1\" velocity=\"1\"/></joint></robot>");
  const std::string msg = error_of(urdf, franka_ / "spheres.yaml");
  EXPECT_NE(msg.find("joint j1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("xyz=\"0 0 zero\""), std::string::npos) << msg;
}

TEST_F(RobotFiles, SphereOnUnknownLinkIsNamed) {
  const auto spheres = write("s.yaml", "collision_spheres:\n  panda_link9:\n    - {center: [0, 0, 0], radius: 0.1}\n");
  const std::string msg = error_of(franka_ / "franka_panda.urdf", spheres);
  EXPECT_NE(msg.find("s.yaml:2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("link panda_link9"), std::string::npos) << msg;
}

TEST_F(RobotFiles, BadRadiusAndUnknownKeyAreNamed) {
  auto spheres = write("r.yaml", "collision_spheres:\n  panda_link1:\n    - {center: [0, 0, 0], radius: big}\n");
  std::string msg = error_of(franka_ / "franka_panda.urdf", spheres);
  EXPECT_NE(msg.find("collision_spheres.panda_link1[0].radius"), std::string::npos) << msg;
  spheres = write("k.yaml", "collision_sphere: {}\n");
  msg = error_of(franka_ / "franka_panda.urdf", spheres);
  EXPECT_NE(msg.find("unknown key \"collision_sphere\""), std::string::npos) << msg;
}

TEST(XmlReader, CommentsDeclarationsAndEntities) {
  const XmlElement root =
      parse_xml("<?xml version=\"1.0\"?>\n<!-- c --><r a='x &amp; y'><!-- <b/> --><c k=\"1\"/>text</r>", "t");
  EXPECT_EQ(root.name, "r");
  EXPECT_EQ(*root.attribute("a"), "x & y");
  ASSERT_EQ(root.children.size(), 1u);
  EXPECT_EQ(*root.children[0].attribute("k"), "1");
  EXPECT_THROW(parse_xml("<r><c></r>", "t"), ConfigError);
  EXPECT_THROW(parse_xml("<r a=1/>", "t"), ConfigError);
  EXPECT_THROW(parse_xml("<r/><s/>", "t"), ConfigError);
}

}  // namespace
}  // namespace vapr::planner
