#pragma once

/// @file
/// The typed configuration of one episode: the canonical cell configuration (cell.h,
/// episode_config.h) read once into a struct per concern. ParseEpisodeConfig validates every
/// field and names its JSON path; the sweep calls it for every cell when the sweep is read, and
/// the episode runner works from the structs alone.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "common/eigen_types.h"
#include "sim/sensors.h"

namespace adb::harness {

/// The desired trajectory of a robot entry.
enum class TrajectoryKind { kJointSines, kFigureEight };

/// The robot, its trajectory and its PD gains (the canonical `robot` object).
struct RobotSettings {
  std::string name;
  std::string urdf;      // the file's name (for messages)
  std::string urdf_xml;  // the robot's URDF text
  int nq = 0;
  Eigen::VectorXd q0;         // start pose and trajectory centre [rad] (nq)
  Eigen::VectorXd amplitude;  // of the joint sines [rad] (nq)
  Eigen::VectorXd kp, kd;     // PD gains (nq) [N m/rad], [N m s/rad]
  TrajectoryKind trajectory = TrajectoryKind::kJointSines;
  double period = 4.0;  // of the trajectory [s]
  /// The figure-eight's centre [m] (none: in front of the end effector at q0) and its width
  /// and height [m].
  std::optional<Eigen::Vector3d> figure_eight_center;
  double figure_eight_width = 0.15;
  double figure_eight_height = 0.1;
  double natural_frequency = 20.0;  // of the tracking loop [rad/s]
  double damping_ratio = 1.0;
};

/// The sensors (the canonical `noise` object).
struct NoiseSettings {
  std::string name;
  sim::SensorConfig sensors;
};

/// What a seed varies besides the noise and schedule streams, as a repeated experiment would:
/// bounds of uniform draws from the stream Rng(seed, "variation") (variation.h). All zero: the
/// trajectory and start state of every seed are the nominal ones.
struct VariationSettings {
  double initial_q = 0.0;   // start joint angles, each within +-initial_q of the path [rad]
  double initial_qd = 0.0;  // start joint velocities, within +-initial_qd of the path [rad/s]
  double phase = 0.0;       // each joint sine (or the figure-eight) shifted by +-phase [rad]
  double amplitude = 0.0;   // each amplitude (or the eight's width, height) x (1 +- amplitude)

  bool off() const {
    return initial_q == 0.0 && initial_qd == 0.0 && phase == 0.0 && amplitude == 0.0;
  }
};

/// The episode settings (the canonical `episode` object; see ResolveEpisodeSettings).
struct EpisodeSettings {
  double dt = 0.001;                        // control period [s]
  int iterations = 20;                      // trajectory periods of the test episode
  int pd_iterations = 3;                    // opening periods under pure PD, full gains
  double final_gain_scale = 0.5;            // the gains' factor in the last period
  bool rk4 = false;                         // the plant integrates with RK4
  int training_iterations = 3;              // periods of a training phase, by default
  int series_points = 1500;                 // at most about this many points of the time series
  double divergence_velocity_factor = 3.0;  // a joint faster than this x its limit diverges
  std::optional<double> adaptation_window;  // [s]; none: one trajectory period
  double adaptation_delta = 0.001;          // of the adaptation rule [rad]
  double adaptation_factor = 1.2;
  VariationSettings variation;  // the default is on (ResolveEpisodeSettings)

  /// The gain scale of `iteration`: 1 during the PD iterations, then lowered linearly to
  /// `final_gain_scale` in the last one.
  double GainScale(int iteration) const;
};

/// The method (the canonical `method` object).
struct MethodSettings {
  std::string name;
  std::string label;      // `name[k=v,...]`; the name when the configuration has none
  nlohmann::json params;  // validated by the method registry when the sweep was read
};

/// The load schedule (the canonical `load` object, as LoadSchedule takes it).
struct LoadSettings {
  std::string name;
  std::string type;
  nlohmann::json canonical;
};

/// One episode's configuration, a struct per concern.
struct EpisodeConfig {
  RobotSettings robot;
  MethodSettings method;
  LoadSettings load;
  NoiseSettings noise;
  std::uint64_t seed = 0;
  EpisodeSettings episode;
};

/// Reads and validates a canonical cell configuration {"robot", "method", "load", "noise",
/// "seed", "episode"}.
/// @throws ConfigError naming `file` and the JSON path of the first bad field (`path` +
///   ".robot.kp[1]" and so on; `path` may be empty).
EpisodeConfig ParseEpisodeConfig(const nlohmann::json& config, const std::string& file,
                                 const std::string& path = "");

/// The most control steps an episode's trajectory period, test episode or training phase may
/// count (step indices are ints).
inline constexpr double kMaxEpisodeSteps = 2147483647.0;
/// Estimated memory an episode records per control step of the test episode (recorders and a
/// method's per-step state) and of a training phase (the recorded samples) [bytes].
inline constexpr double kTestBytesPerStep = 128.0;
inline constexpr double kTrainingBytesPerStep = 320.0;

/// The memory of this machine [bytes] (its physical memory), the bound of what an episode may
/// record.
double MemoryBudgetBytes();

/// Refuses `steps` control steps of `what` (e.g. "the test episode") that need `bytes` of
/// memory: more steps than kMaxEpisodeSteps, or more bytes than MemoryBudgetBytes().
/// @throws ConfigError naming `file` and `path`, with the steps and the memory.
void CheckSteps(double steps, double bytes, const std::string& what, double period_steps,
                const std::string& file, const std::string& path);

}  // namespace adb::harness
