#pragma once

/// @file
/// The physics side of a sweep file: what a robot, load, noise and episode entry may say, their
/// defaults, and their validation. The sweep parser (sweep_config.h) calls these once per entry
/// and stores the canonical JSON they return in each cell's configuration; the episode runner
/// reads that canonical JSON back once, into its typed form (episode_settings.h). All of them
/// throw ConfigError naming `file` and the JSON path.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/arm_model.h"

namespace adb::harness {

/// A robot entry: `"arm3"` (a name of assets/robots/<name>.urdf), `"path/to/any.urdf"`, or
/// `{"name"|"urdf": ..., "kp": [...], "kd": [...], "q0": [...], "amplitude": [...],
///   "payload_links": [...]}` overriding the derived defaults.
/// Returns the canonical object {"name", "urdf" (the file's name), "urdf_xml" (its text: the
/// cell carries its robot, so ids and results do not depend on the file's location), "kp",
/// "kd", "q0", "amplitude", ...} with gains, default pose and trajectory amplitudes derived from
/// the robot's mass matrix and joint limits where the entry does not set them.
nlohmann::json ResolveRobotEntry(const nlohmann::json& entry, const std::string& file,
                                 const std::string& path, const std::filesystem::path& assets_dir);

/// A load entry: a name of assets/loads/<name>.json, or an inline schedule object
/// {"name", "type": "static"|"random_switch"|"sudden"|"continuous", ...} whose payloads are
/// names of assets/payloads/<name>.json or inline payload objects. Every payload is checked
/// against every robot of the sweep (`robots`, canonical entries), so an unknown link is caught
/// before anything runs. Returns the canonical schedule with payloads inlined.
nlohmann::json ResolveLoadEntry(const nlohmann::json& entry, const std::string& file,
                                const std::string& path, const std::filesystem::path& assets_dir,
                                const std::vector<nlohmann::json>& robots);

/// A noise entry: a number s >= 0 (joint position noise s [rad] and velocity noise s [rad/s]),
/// or {"name", "q", "qd", "tau", "qdd_cutoff_hz"}. Returns {"name", "q", "qd", "tau",
/// "qdd_cutoff_hz"}.
nlohmann::json ResolveNoiseEntry(const nlohmann::json& entry, const std::string& file,
                                 const std::string& path);

/// The `episode` object (may be absent: pass null) with defaults filled in; unknown keys and
/// bad values are errors. Its `variation` (what a seed varies besides the noise and schedule
/// streams: the start state and the trajectory; episode_settings.h) is an object
/// {"initial_q" [rad], "initial_qd" [rad/s], "phase" [rad], "amplitude" [fraction]} whose absent
/// keys take the defaults {0.01, 0.01, 0.1, 0.03}, `true` (the defaults), or "off" / false (all
/// zero); canonical: the object with its four bounds.
nlohmann::json ResolveEpisodeSettings(const nlohmann::json& episode, const std::string& file,
                                      const std::string& path);

/// The ArmModel of a canonical robot entry (parsed from its embedded URDF text).
/// A payload entry (a name of assets/payloads/<name>.json, a path, or an inline object) checked
/// against every robot of `robots` (canonical entries): its canonical object {"name", "link",
/// "mass", "com", "inertia": [ixx, ixy, ixz, iyy, iyz, izz]}, the form AttachCanonicalPayload
/// (load_schedule.h) reads. "none" is a payload of no mass (the empty condition of a list).
/// @throws std::exception (ConfigError) naming `file` and `path` for a missing or invalid payload
///         or one that does not fit a robot.
nlohmann::json ResolvePayloadEntry(const nlohmann::json& entry, const std::string& file,
                                   const std::string& path, const std::filesystem::path& assets_dir,
                                   const std::vector<nlohmann::json>& robots);

sim::ArmModel RobotModel(const nlohmann::json& canonical_robot);

/// The label of a canonical robot, load or noise entry in results and summaries.
std::string EntryLabel(const nlohmann::json& canonical);

}  // namespace adb::harness
