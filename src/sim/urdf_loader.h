#pragma once

/// @file
/// Builds an ArmModel from a URDF document (parsed by urdfdom).
///
/// Accepted: a tree whose movable joints form one serial chain from the root, with revolute or
/// continuous joints; links hanging off the chain through fixed joints (flanges, tools, sensors)
/// are lumped into the moving link they are fixed to, and stay addressable as frames for
/// payloads. Joint friction comes from `<dynamics damping="..." friction="..."/>`.
/// The end effector is the deepest frame fixed to the last moving link (the leaf of its fixed
/// subtree when there is exactly one), else the last link's origin.

#include <filesystem>
#include <string>

#include "sim/arm_model.h"

namespace adb::sim {

/// Loads and validates the URDF file at `path`.
/// @throws std::exception (ConfigError) naming the file and the element when the file is missing,
///         the XML is malformed, the chain is not serial, a joint type is unsupported, a mass is
///         negative or an inertia is not symmetric positive definite.
ArmModel LoadArmModel(const std::filesystem::path& path);

/// As LoadArmModel, from URDF text; `source` names it in messages.
ArmModel ParseArmModel(const std::string& urdf_xml, const std::string& source);

/// Resolves a robot entry of a sweep: a name of `assets/robots/<name>.urdf` under `assets_dir`,
/// or a path to any URDF file.
/// @throws std::exception (ConfigError) if neither exists.
std::filesystem::path ResolveRobotPath(const std::string& entry,
                                       const std::filesystem::path& assets_dir);

}  // namespace adb::sim
