// Tests for sim/urdf_loader.cc.

#include "sim/urdf_loader.h"

#include <gtest/gtest.h>

#include <fstream>

#include "common/config_error.h"
#include "fixture.h"

namespace adb::sim {
namespace {

using test::AssetsDir;
using test::MakeSevenDofArm;
using test::MakeThreeLinkArm;

// a two-link arm whose pieces the tests below break one at a time
std::string TwoLink(const std::string& mass1 = "1.0",
                    const std::string& inertia1 =
                        "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"",
                    const std::string& type2 = "revolute", const std::string& extra = "") {
  return R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="3"/>
    <dynamics damping="0.1" friction="0.2"/></joint>
  <link name="l1"><inertial><origin xyz="0.1 0 0"/><mass value=")" +
         mass1 + R"("/>
    <inertia )" +
         inertia1 + R"(/></inertial></link>
  <joint name="j2" type=")" +
         type2 + R"("><parent link="l1"/><child link="l2"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
  <link name="l2"><inertial><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  )" + extra +
         R"(
</robot>)";
}

std::string ErrorOf(const std::string& xml) {
  try {
    ParseArmModel(xml, "test.urdf");
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "test.urdf");
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError";
  return "";
}

TEST(UrdfLoaderTest, LoadsTheThreeLinkArm) {
  const ArmModel m = MakeThreeLinkArm();
  EXPECT_EQ(m.nq, 3);
  EXPECT_EQ(m.name, "arm3");
  EXPECT_EQ(m.links[0].name, "upper_arm");
  EXPECT_DOUBLE_EQ(m.links[0].inertia.mass, 2.0);
  EXPECT_DOUBLE_EQ(m.joints[0].damping, 0.05);
  EXPECT_DOUBLE_EQ(m.joints[0].friction, 0.1);
  EXPECT_TRUE(m.X_LE.translation().isApprox(Vector3d(0.3, 0, 0)));
  EXPECT_GE(m.FindFrame("tool"), 0);
  EXPECT_EQ(m.frames[m.FindFrame("tool")].link, 2);
}

TEST(UrdfLoaderTest, LoadsTheSevenDofArmWithPublishedParameters) {
  const ArmModel m = MakeSevenDofArm();
  EXPECT_EQ(m.nq, 7);
  double total = 0;
  for (const auto& l : m.links) total += l.inertia.mass;
  EXPECT_NEAR(total, 5.76 + 6.35 + 3.5 * 3 + 1.8 + 1.2, 1e-12);
  EXPECT_DOUBLE_EQ(m.joints[0].effort_limit, 320);
  EXPECT_DOUBLE_EQ(m.joints[6].upper, 3.054);
  EXPECT_TRUE(m.X_LE.translation().isApprox(Vector3d(0, 0, 0.045)));
}

TEST(UrdfLoaderTest, LumpsFixedLinksIntoTheirParent) {
  const std::string extra = R"(<joint name="f" type="fixed"><parent link="l2"/><child link="tool"/>
    <origin xyz="0 0 0.1"/></joint>
    <link name="tool"><inertial><origin xyz="0 0 0"/><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>)";
  const ArmModel m = ParseArmModel(
      TwoLink("1.0", "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"",
              "revolute", extra),
      "t.urdf");
  ASSERT_EQ(m.nq, 2);
  EXPECT_DOUBLE_EQ(m.links[1].inertia.mass, 1.0);
  EXPECT_TRUE(m.links[1].inertia.com.isApprox(Vector3d(0, 0, 0.05)));
  EXPECT_TRUE(m.X_LE.translation().isApprox(Vector3d(0, 0, 0.1)));
}

TEST(UrdfLoaderTest, MissingFileNamesIt) {
  try {
    LoadArmModel("/nonexistent/robot.urdf");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/robot.urdf");
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
}

TEST(UrdfLoaderTest, MalformedXmlIsAnError) {
  const std::string what = ErrorOf("<robot name=\"x\"><link name=\"a\"></robot");
  EXPECT_NE(what.find("test.urdf"), std::string::npos) << what;
  EXPECT_NE(what.find("cannot parse URDF"), std::string::npos) << what;
}

TEST(UrdfLoaderTest, NegativeMassNamesTheLink) {
  const std::string what = ErrorOf(TwoLink("-1.0"));
  EXPECT_NE(what.find("link 'l1'"), std::string::npos) << what;
  EXPECT_NE(what.find("mass"), std::string::npos) << what;
}

TEST(UrdfLoaderTest, NonPositiveDefiniteInertiaNamesTheLink) {
  const std::string what = ErrorOf(
      TwoLink("1.0", "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"-0.01\" iyz=\"0\" izz=\"0.01\""));
  EXPECT_NE(what.find("link 'l1'"), std::string::npos) << what;
  EXPECT_NE(what.find("positive definite"), std::string::npos) << what;
}

TEST(UrdfLoaderTest, TriangleInequalityIsChecked) {
  const std::string what = ErrorOf(
      TwoLink("1.0", "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.05\""));
  EXPECT_NE(what.find("triangle inequality"), std::string::npos) << what;
}

TEST(UrdfLoaderTest, UnsupportedJointTypeNamesTheJoint) {
  const std::string what = ErrorOf(TwoLink(
      "1.0", "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"", "prismatic"));
  EXPECT_NE(what.find("joint 'j2'"), std::string::npos) << what;
  EXPECT_NE(what.find("prismatic"), std::string::npos) << what;
}

TEST(UrdfLoaderTest, BranchingChainIsNotSerial) {
  const std::string extra =
      R"(<joint name="j3" type="revolute"><parent link="l1"/><child link="l3"/>
    <origin xyz="0 0.1 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="10" velocity="3"/></joint>
    <link name="l3"><inertial><mass value="0.5"/>
    <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>)";
  const std::string what =
      ErrorOf(TwoLink("1.0", "ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.01\" iyz=\"0\" izz=\"0.01\"",
                      "revolute", extra));
  EXPECT_NE(what.find("not serial"), std::string::npos) << what;
  EXPECT_NE(what.find("link 'l1'"), std::string::npos) << what;
}

TEST(UrdfLoaderTest, ResolvesRobotNamesAndRejectsUnknownOnes) {
  EXPECT_EQ(ResolveRobotPath("arm3", AssetsDir()).filename(), "arm3.urdf");
  EXPECT_THROW(ResolveRobotPath("no_such_robot", AssetsDir()), ConfigError);
  EXPECT_THROW(ResolveRobotPath("/tmp/none/x.urdf", AssetsDir()), ConfigError);
}

}  // namespace
}  // namespace adb::sim
