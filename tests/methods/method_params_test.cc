// Tests for the typed parameters of the built-in methods: multi-model's and em-separation's
// structs read every validated parameter and write it back unchanged, the enums round-trip
// through their names, and values that do not go together are refused when the sweep is read.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/config_error.h"
#include "methods/builtin.h"
#include "methods/feedback.h"
#include "methods/multi_model_params.h"

namespace adb::methods {
namespace {

using nlohmann::json;

json Validate(const char* method, const json& given) {
  const harness::MethodRegistry& reg = BuiltinMethods();
  return reg.ValidateParams(*reg.Find(method), given, "sweep.json", "methods[0]");
}

TEST(MethodParamsTest, MultiModelParamsRoundTrip) {
  const json defaults = Validate("multi-model", json::object());
  EXPECT_EQ(MultiModelParams{}.ToJson(), defaults);
  const MultiModelParams d = MultiModelParams::Parse(defaults);
  EXPECT_EQ(d.models, ContextModels::kLwpr);
  EXPECT_EQ(d.temporal, TemporalModel::kHmm);
  EXPECT_EQ(d.variance, ObservationVariance::kLwpr);
  EXPECT_EQ(d.feedforward, Feedforward::kArgmax);
  EXPECT_EQ(d.stay_probability, 0.999);
  const json given = {{"models", "true"},        {"temporal", "none"},
                      {"variance", "constant"},  {"sigma", 0.3},
                      {"stay_probability", 0.9}, {"feedforward", "mixture"},
                      {"train_online", false},   {"lwpr", {{"w_gen", 0.3}}}};
  const json validated = Validate("multi-model", given);
  const MultiModelParams p = MultiModelParams::Parse(validated);
  EXPECT_EQ(p.models, ContextModels::kTrue);
  EXPECT_EQ(p.temporal, TemporalModel::kNone);
  EXPECT_EQ(p.variance, ObservationVariance::kConstant);
  EXPECT_EQ(p.sigma, 0.3);
  EXPECT_EQ(p.stay_probability, 0.9);
  EXPECT_EQ(p.feedforward, Feedforward::kMixture);
  EXPECT_FALSE(p.train_online);
  EXPECT_EQ(p.lwpr, (json{{"w_gen", 0.3}}));
  EXPECT_EQ(p.ToJson(), validated);
  EXPECT_EQ(p.ToJson(), given);
}

TEST(MethodParamsTest, EveryVarianceRoundTrips) {
  for (const ObservationVariance v : {ObservationVariance::kLwpr, ObservationVariance::kLwprPooled,
                                      ObservationVariance::kConstant}) {
    const std::string& name = ObservationVarianceNames().Name(v);
    const json validated = Validate("multi-model", {{"variance", name}});
    EXPECT_EQ(MultiModelParams::Parse(validated).variance, v) << name;
    EXPECT_EQ(MultiModelParams::Parse(validated).ToJson().at("variance"), name);
  }
  EXPECT_EQ(ObservationVarianceNames().names(),
            (std::vector<std::string>{"lwpr", "lwpr_pooled", "constant"}));
}

TEST(MethodParamsTest, EmSeparationParamsRoundTrip) {
  const json defaults = Validate("em-separation", json::object());
  EXPECT_EQ(EmSeparationParams{}.ToJson(), defaults);
  const json given = {{"em_iterations", 9},        {"collect_iterations", 4},
                      {"em_restarts", 3},          {"em_initial", "sample"},
                      {"em_coarse_iterations", 2}, {"em_coarse_scale", 0.5},
                      {"m_step_epochs", 2},        {"temporal", "none"}};
  const json validated = Validate("em-separation", given);
  const EmSeparationParams p = EmSeparationParams::Parse(validated);
  EXPECT_EQ(p.em_iterations, 9);
  EXPECT_EQ(p.collect_iterations, 4);
  EXPECT_EQ(p.em_restarts, 3);
  EXPECT_EQ(p.em_initial, EmInitial::kSample);
  EXPECT_EQ(p.em_coarse_iterations, 2);
  EXPECT_EQ(p.em_coarse_scale, 0.5);
  EXPECT_EQ(p.m_step_epochs, 2);
  EXPECT_EQ(p.shared.temporal, TemporalModel::kNone);
  EXPECT_EQ(p.ToJson(), validated);
}

TEST(MethodParamsTest, ValuesThatDoNotGoTogetherAreRefusedWithThePath) {
  try {
    Validate("em-separation", {{"models", "true"}, {"variance", "lwpr_pooled"}});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "sweep.json: methods[0].params: variance: must be \"constant\" with models \"true\" "
              "(the true models give no confidence bound), got \"lwpr_pooled\"");
  }
  // the struct refuses them too, should it be given unvalidated parameters
  json unchecked = Validate("multi-model", json::object());
  unchecked["models"] = "true";
  EXPECT_THROW(MultiModelParams::Parse(unchecked), std::invalid_argument);
  EXPECT_NO_THROW(Validate("multi-model", {{"models", "true"}, {"variance", "constant"}}));
}

TEST(MethodParamsTest, TheOracleControllerIsOneOfTheControlLaws) {
  EXPECT_EQ(Validate("oracle", json::object()),
            (json{{"controller", "composite"}, {"gain_schedule", true}}));
  const json validated = Validate("oracle", {{"controller", "computed_torque"}});
  EXPECT_EQ(ControlLawNames().Parse(validated.at("controller")), ControlLaw::kComputedTorque);
  try {
    Validate("oracle", {{"controller", "pid"}});
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "sweep.json: methods[0].params.controller: must be \"composite\" or "
              "\"computed_torque\", got \"pid\"");
  }
}

TEST(MethodParamsTest, TheEmCountsAreIntegersAtLeastTheirMinimum) {
  for (const char* key : {"em_iterations", "collect_iterations", "em_restarts", "m_step_epochs"}) {
    try {
      Validate("em-separation", {{key, 0}});
      ADD_FAILURE() << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("sweep.json: methods[0].params.") + key +
                                           ": must be at least 1, got 0");
    }
    EXPECT_EQ(Validate("em-separation", {{key, 1}}).at(key), 1);
  }
  EXPECT_EQ(Validate("em-separation", {{"em_coarse_iterations", 0}}).at("em_coarse_iterations"), 0);
}

}  // namespace
}  // namespace adb::methods
