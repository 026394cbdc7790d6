#pragma once

/// @file
/// Payloads: rigid bodies mounted on a link of the arm (a tool load, a bag, weights on an
/// intermediate link). A payload is data (assets/payloads/*.json); the true payload is a
/// parameter of the plant that only the harness changes.
///
/// JSON form (all lengths in metres, masses in kg, inertias in kg m^2, in the frame named by
/// `link`):
/// ```
/// {"name": "bottle", "link": "tool0", "mass": 1.5, "com": [0, 0, 0.05],
///  "inertia": [ixx, iyy, izz] | [ixx, ixy, ixz, iyy, iyz, izz]
///           | {"box": [x, y, z]} | {"sphere": r} | {"cylinder": [r, h]} | {"point": true}}
/// ```
/// `link` names any frame of the arm (a moving link or one lumped into it), or `@k` for the link
/// moved by joint k (1-based) on any robot; omitted, the payload sits in the end-effector frame.
/// The inertia is about the payload's centre of mass; a shape gives that of a solid of uniform
/// density (cylinder axis along z).

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/arm_model.h"

namespace adb::sim {

/// A payload as written in a file, before it is attached to a particular arm.
struct PayloadSpec {
  std::string name;
  std::string frame;       // frame name; empty: the end effector
  SpatialInertia inertia;  // in that frame (inertia about the COM)
};

/// A payload attached to one moving link of an ArmModel.
struct Payload {
  std::string name;
  int link = 0;            // index of the moving link
  SpatialInertia inertia;  // in that link's frame
};

/// Parses a payload object. `file` and `path` name it in errors.
/// @throws std::exception (ConfigError) on unknown keys, negative or non-finite mass, bad com or
///         an inertia that is not symmetric positive semidefinite.
PayloadSpec ParsePayloadSpec(const nlohmann::json& j, const std::string& file,
                             const std::string& path);

/// Loads `assets_dir/payloads/<name>.json`, or a path to a payload file.
/// @throws std::exception (ConfigError) if it is missing or invalid.
PayloadSpec LoadPayloadSpec(const std::string& entry, const std::filesystem::path& assets_dir);

/// Attaches a payload to `model`: resolves its frame and expresses it in the link frame.
/// @throws std::exception (ConfigError) if the frame is not a frame of the arm.
Payload AttachPayload(const ArmModel& model, const PayloadSpec& spec, const std::string& file,
                      const std::string& path);

/// The summed mass properties of every payload on `link`, in that link's frame.
SpatialInertia PayloadOnLink(const std::vector<Payload>& payloads, int link);

/// The inertia about the centre of mass of a solid of uniform density and mass `mass` [kg]
/// given by a shape object `{"box": [x, y, z]} | {"sphere": r} | {"cylinder": [r, h]} |
/// {"point": true}` (lengths [m], cylinder axis along z), in the shape's axes [kg m^2].
/// `file` and `path` name the object in errors.
/// @throws std::exception (ConfigError) if the object is not exactly one valid shape.
Matrix3d ShapeInertia(const nlohmann::json& shape, double mass, const std::string& file,
                      const std::string& path);

/// The ten inertial parameters (InertialParameters: [m, m cx, m cy, m cz, Ixx, Ixy, Ixz, Iyy,
/// Iyz, Izz], inertia about the link origin, in link `link`'s frame) of the payloads on `link`,
/// summed; zero when none sits there. The link regressor (dynamics.h) times this is what the
/// payloads add to the rigid-body inverse dynamics. Allocation-free.
Vector10d PayloadInertialParameters(const std::vector<Payload>& payloads, int link);

/// The ten inertial parameters of moving link `link` of `model` together with the payloads on
/// it, in the same convention: the link regressor times this is the link's whole contribution
/// to the rigid-body inverse dynamics. Allocation-free.
/// @throws std::exception if `link` is not in [0, nq).
Vector10d LinkInertialParameters(const ArmModel& model, const std::vector<Payload>& payloads,
                                 int link);

}  // namespace adb::sim
