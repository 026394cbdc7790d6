// Tests for sim/payload.cc.

#include "sim/payload.h"

#include <gtest/gtest.h>

#include "common/config_error.h"
#include "fixture.h"

namespace adb::sim {
namespace {

using nlohmann::json;

std::string ErrorOf(const json& j) {
  try {
    ParsePayloadSpec(j, "p.json", "loads[0]");
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected a ConfigError for " << j.dump();
  return "";
}

TEST(PayloadTest, ParsesShapesAndMatrices) {
  const PayloadSpec s = ParsePayloadSpec(
      json::parse(R"({"name": "b", "mass": 2, "com": [0, 0, 0.1], "inertia": {"sphere": 0.1}})"),
      "", "");
  EXPECT_DOUBLE_EQ(s.inertia.mass, 2.0);
  EXPECT_NEAR(s.inertia.inertia(0, 0), 0.4 * 2 * 0.01, 1e-15);
  const PayloadSpec f = ParsePayloadSpec(
      json::parse(R"({"mass": 1, "inertia": [0.02, 0.001, 0, 0.03, 0, 0.04]})"), "", "");
  EXPECT_DOUBLE_EQ(f.inertia.inertia(1, 0), 0.001);
}

TEST(PayloadTest, BadPayloadsNameTheField) {
  EXPECT_NE(ErrorOf(json::parse(R"({"mass": -1})")).find("loads[0].mass: must be >= 0"),
            std::string::npos);
  EXPECT_NE(
      ErrorOf(json::parse(R"({"mass": 1, "colour": "red"})")).find("loads[0].colour: unknown key"),
      std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"mass": 1, "com": [0, 0]})")).find("loads[0].com"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"mass": 1, "inertia": [1, 0, 0, -1, 0, 1]})"))
                .find("positive definite"),
            std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({})")).find("loads[0].mass: missing"), std::string::npos);
  EXPECT_NE(ErrorOf(json::parse(R"({"mass": "heavy"})")).find("must be a number"),
            std::string::npos);
}

TEST(PayloadTest, AttachesToNamedFramesIndexesAndTheEndEffector) {
  const ArmModel arm = test::MakeThreeLinkArm();
  PayloadSpec s;
  s.inertia.mass = 1.0;
  s.inertia.com = Vector3d(0.01, 0, 0);
  const Payload ee = AttachPayload(arm, s, "", "");
  EXPECT_EQ(ee.link, 2);
  EXPECT_TRUE(ee.inertia.com.isApprox(Vector3d(0.31, 0, 0)));
  s.frame = "@2";
  EXPECT_EQ(AttachPayload(arm, s, "", "").link, 1);
  s.frame = "@9";
  EXPECT_THROW(AttachPayload(arm, s, "", ""), ConfigError);
  s.frame = "gripper";
  try {
    AttachPayload(arm, s, "sweep.json", "loads[1].payload");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(
        std::string(e.what()).find("sweep.json: loads[1].payload.link: unknown link 'gripper'"),
        std::string::npos)
        << e.what();
  }
}

TEST(PayloadTest, AssetPayloadsLoad) {
  for (const char* name : {"none", "point_0.5kg", "point_1kg", "point_2kg", "offset_bar_1kg",
                           "bag_3kg", "weights_link4_2kg", "weights_link2_1kg"}) {
    EXPECT_NO_THROW(LoadPayloadSpec(name, test::AssetsDir())) << name;
  }
  EXPECT_THROW(LoadPayloadSpec("no_such_payload", test::AssetsDir()), ConfigError);
}

TEST(PayloadTest, InertialParametersRoundTrip) {
  Rng rng(3);
  const Payload p = test::MakeRandomPayload(0, &rng);
  const SpatialInertia back = FromInertialParameters(InertialParameters(p.inertia));
  EXPECT_NEAR(back.mass, p.inertia.mass, 1e-14);
  EXPECT_TRUE(test::CompareMatrices(back.com, p.inertia.com, 1e-14));
  EXPECT_TRUE(test::CompareMatrices(back.inertia, p.inertia.inertia, 1e-14));
}

}  // namespace
}  // namespace adb::sim
