#pragma once

// A sweep of one method entry on arm3 that must be refused when it is read, for the methods'
// bad-parameter tests.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "common/config_error.h"
#include "fixture.h"
#include "harness/sweep_config.h"
#include "methods/builtin.h"

namespace adb::test {

/// Parses {"robots": ["arm3"], "methods": [{method, params}], "loads": [load], ...} as
/// "bad.json" and expects a ConfigError naming `path` with `text` in its message.
inline void ExpectMethodEntryError(const std::string& method, const nlohmann::json& params,
                                   const std::string& load, const std::string& path,
                                   const std::string& text) {
  using nlohmann::json;
  const json doc = {{"robots", json::array({"arm3"})},
                    {"methods", json::array({json{{"name", method}, {"params", params}}})},
                    {"loads", json::array({load})},
                    {"noise", json::array({0.0})},
                    {"seeds", json::array({1u})}};
  try {
    harness::ParseSweep(doc, "bad.json", methods::BuiltinMethods(),
                        harness::BuiltinSweepResolvers(methods::BuiltinMethods()), AssetsDir());
    ADD_FAILURE() << "no error for " << method << " " << params.dump();
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.json: " + path), std::string::npos) << what;
    EXPECT_NE(what.find(text), std::string::npos) << what;
  }
}

}  // namespace adb::test
