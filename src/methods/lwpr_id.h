#pragma once

/// @file
/// adaptbench's LWPR configuration for inverse dynamics (q, qd, qdd) -> tau over normalised
/// inputs, shared by the methods that learn with LWPR.

#include <nlohmann/json.hpp>
#include <string>

#include "harness/method.h"
#include "learn/lwpr_config.h"
#include "learn/lwpr_model.h"

namespace adb::methods {

/// The defaults (init_D 0.5 over normalised inputs, w_gen 0.2, diagonal D kept fixed, ...).
nlohmann::json LwprIdDefaults();

/// The configuration for the cell's robot: defaults, then `overrides`, then the input and
/// output normalisation from the context's state and torque scales unless overridden.
/// @throws std::exception (ConfigError) for an invalid configuration.
learn::LwprConfig MakeLwprIdConfig(const harness::MethodContext& ctx,
                                   const nlohmann::json& overrides);

/// "" if the defaults with `overrides` are a valid configuration for a 3-joint or a 7-joint arm,
/// otherwise the error message (naming the key).
std::string CheckLwprIdOverrides(const nlohmann::json& overrides);

/// The numbers an LWPR model holds: per receptive field its statistics, centre and metric
/// (MethodCosts::parameters).
long LwprStateSize(const learn::LwprModel& model);

}  // namespace adb::methods
