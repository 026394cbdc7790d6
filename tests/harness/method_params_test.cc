// Tests for the typed parameter specifications of harness/method.h: each helper's default,
// the values it accepts and rejects with the file, the JSON path and the allowed values, and
// enum parameters read back through their names.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/config_error.h"
#include "harness/method.h"

namespace adb::harness {
namespace {

using nlohmann::json;

enum class Shape { kBox, kSphere, kCylinder };

const EnumNames<Shape>& ShapeNames() {
  static const EnumNames<Shape> names{
      {"box", Shape::kBox}, {"sphere", Shape::kSphere}, {"cylinder", Shape::kCylinder}};
  return names;
}

// a method with one parameter of every kind
MethodInfo TypedMethod() {
  MethodInfo info;
  info.name = "typed";
  info.params = {Bool("flag", true, "a switch"),
                 IntAtLeast("count", 3, 1, "at least one"),
                 IntAtLeast("extra", 0, 0, "zero or more"),
                 PositiveNumber("sigma", 0.5, "a scale"),
                 NumberInRange("p", 0.25, {0.0, 1.0}, "a probability"),
                 NumberInRange("f", 1.0, {0.0, 1.0, /*lo_open=*/true}, "a factor"),
                 NumberInRange("open", 0.5, {-1.0, 2.5, true, true}, "inside"),
                 OneOf("shape", Shape::kSphere, ShapeNames(), "a shape"),
                 OneOf("mode", "fast", {"fast", "exact"}, "a mode"),
                 JsonObject("learner", "a learner configuration")};
  info.make = [](const MethodContext&) -> std::unique_ptr<Method> { return nullptr; };
  return info;
}

class MethodParamsTest : public ::testing::Test {
 protected:
  MethodParamsTest() { registry_.Register(TypedMethod()); }

  json Validate(const json& given) const {
    return registry_.ValidateParams(*registry_.Find("typed"), given, "sweep.json", "methods[1]");
  }
  // the error message for `given`, or "(no error)"
  std::string Error(const json& given) const {
    try {
      Validate(given);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "(no error)";
  }

  MethodRegistry registry_;
};

TEST_F(MethodParamsTest, DefaultsAreFilledInWithTheirKinds) {
  const json p = Validate(json::object());
  EXPECT_EQ(p.dump(),
            R"({"count":3,"extra":0,"f":1.0,"flag":true,"learner":{},"mode":"fast","open":0.5,)"
            R"("p":0.25,"shape":"sphere","sigma":0.5})");
  EXPECT_TRUE(p.at("count").is_number_integer());
  EXPECT_TRUE(p.at("f").is_number_float());
}

TEST_F(MethodParamsTest, ValuesInsideTheBoundsAreKept) {
  const json p = Validate({{"flag", false},
                           {"count", 1},
                           {"extra", 0},
                           {"sigma", 1e-9},
                           {"p", 1.0},
                           {"f", 1e-12},
                           {"open", 2.4},
                           {"shape", "cylinder"},
                           {"mode", "exact"},
                           {"learner", {{"w_gen", 0.1}}}});
  EXPECT_EQ(p.at("flag"), false);
  EXPECT_EQ(p.at("count"), 1);
  EXPECT_EQ(p.at("sigma"), 1e-9);
  EXPECT_EQ(p.at("p"), 1.0);
  EXPECT_EQ(p.at("open"), 2.4);
  EXPECT_EQ(p.at("shape"), "cylinder");
  EXPECT_EQ(p.at("mode"), "exact");
  EXPECT_EQ(p.at("learner"), (json{{"w_gen", 0.1}}));
  EXPECT_EQ(Validate({{"p", 0}}).at("p"), 0);
}

TEST_F(MethodParamsTest, BadValuesNameTheFileThePathAndTheBound) {
  const std::string at = "sweep.json: methods[1].params.";
  EXPECT_EQ(Error({{"count", 0}}), at + "count: must be at least 1, got 0");
  EXPECT_EQ(Error({{"extra", -3}}), at + "extra: must be at least 0, got -3");
  EXPECT_EQ(Error({{"count", 3000000000LL}}),
            at + "count: must be at most 2147483647, got 3000000000");
  EXPECT_EQ(Error({{"count", 2.5}}), at + "count: must be an integer, got 2.5");
  EXPECT_EQ(Error({{"sigma", 0}}), at + "sigma: must be positive, got 0");
  EXPECT_EQ(Error({{"sigma", -0.5}}), at + "sigma: must be positive, got -0.5");
  EXPECT_EQ(Error({{"p", 1.5}}), at + "p: must be in [0, 1], got 1.5");
  EXPECT_EQ(Error({{"p", -0.1}}), at + "p: must be in [0, 1], got -0.1");
  EXPECT_EQ(Error({{"f", 0}}), at + "f: must be in (0, 1], got 0");
  EXPECT_EQ(Error({{"open", 2.5}}), at + "open: must be in (-1, 2.5), got 2.5");
  EXPECT_EQ(Error({{"open", -1}}), at + "open: must be in (-1, 2.5), got -1");
  EXPECT_EQ(Error({{"flag", 1}}), at + "flag: must be a boolean, got 1");
  EXPECT_EQ(Error({{"learner", 1}}), at + "learner: must be an object, got 1");
}

TEST_F(MethodParamsTest, AStringOutsideItsListNamesTheAllowedValues) {
  const std::string at = "sweep.json: methods[1].params.";
  EXPECT_EQ(Error({{"shape", "cone"}}),
            at + "shape: must be \"box\" or \"sphere\" or \"cylinder\", got "
                 "\"cone\"");
  EXPECT_EQ(Error({{"mode", "Fast"}}), at + "mode: must be \"fast\" or \"exact\", got \"Fast\"");
  EXPECT_EQ(Error({{"shape", 2}}), at + "shape: must be a string, got 2");
}

TEST_F(MethodParamsTest, AnEnumRoundTripsThroughItsName) {
  for (const Shape s : {Shape::kBox, Shape::kSphere, Shape::kCylinder}) {
    const json p = Validate({{"shape", ShapeNames().Name(s)}});
    EXPECT_EQ(ShapeNames().Parse(p.at("shape")), s);
  }
  EXPECT_EQ(ShapeNames().Parse(Validate(json::object()).at("shape")), Shape::kSphere);
  EXPECT_EQ(ShapeNames().names(), (std::vector<std::string>{"box", "sphere", "cylinder"}));
  try {
    ShapeNames().Parse("cone");
    ADD_FAILURE() << "no error for an unknown name";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "must be \"box\" or \"sphere\" or \"cylinder\", got \"cone\"");
  }
  EXPECT_THROW(ShapeNames().Parse(1), std::invalid_argument);
  EXPECT_THROW(ShapeNames().Name(static_cast<Shape>(7)), std::logic_error);
}

TEST(MethodParamSpecTest, ADefaultOutsideItsOwnCheckIsAProgrammingError) {
  EXPECT_THROW(IntAtLeast("n", 0, 1, ""), std::logic_error);
  EXPECT_THROW(PositiveNumber("s", 0.0, ""), std::logic_error);
  EXPECT_THROW(NumberInRange("p", 1.0, {0.0, 1.0, false, true}, ""), std::logic_error);
  EXPECT_THROW(OneOf("m", "slow", {"fast", "exact"}, ""), std::logic_error);
  EXPECT_EQ(ToString(Interval{0.0, 1.0}), "[0, 1]");
  EXPECT_EQ(ToString(Interval{0.0, 0.25, true, false}), "(0, 0.25]");
  EXPECT_EQ(ToString(Interval{-1.5, 2.0, false, true}), "[-1.5, 2)");
}

TEST(MethodLabelTest, TheLabelListsTheGivenParametersSorted) {
  EXPECT_EQ(MethodLabel("typed", json::object()), "typed");
  EXPECT_EQ(MethodLabel("typed", {{"shape", "box"}, {"count", 2}, {"p", 0.5}}),
            "typed[count=2,p=0.5,shape=box]");
}

}  // namespace
}  // namespace adb::harness
