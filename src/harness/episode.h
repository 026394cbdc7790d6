#pragma once

/// @file
/// Runs one cell as a pipeline of stages (episode.cc): reads the cell's canonical configuration
/// once into its typed form (episode_settings.h); builds the robot, the trajectory, the load
/// schedule, the method, the plant and the sensors; runs the training phases the method asks
/// for, then the test episode, both through one shared control step (episode_step.h); and
/// assembles the outcome from the recorders the test episode drives (recorders.h), which
/// measure every metric (metrics.h).

#include "harness/cell.h"
#include "harness/method.h"
#include "harness/snapshots.h"
#include "harness/trajectory.h"

namespace adb::harness {

/// Options of the runner that are not part of a cell's configuration (they never change its
/// numbers).
struct RunOptions {
  bool render = false;  // take the snapshots the sweep asks for
  /// With `render`: the moments to capture (snapshots.h) and what draws them; both must be set.
  const SnapshotSettings* snapshots = nullptr;
  SnapshotWriter write_snapshots;
};

/// Runs `cell` with the methods of `registry`. Returns kDiverged for a simulation that blew up;
/// throws for errors (a bad configuration that slipped through, an I/O failure).
CellOutcome RunEpisode(const CellSpec& cell, const MethodRegistry& registry,
                       const RunOptions& options = {});

/// A cell's method made on its robot, trajectory and load, without a plant: for benchmarks and
/// tests that drive a method step by step. Owns everything the method refers to.
class CellMethod {
 public:
  /// @throws std::exception for a configuration that does not parse or a method that rejects it.
  CellMethod(const nlohmann::json& config, const MethodRegistry& registry);
  ~CellMethod();
  CellMethod(const CellMethod&) = delete;
  CellMethod& operator=(const CellMethod&) = delete;

  Method& method();
  const sim::ArmModel& arm() const;
  const Trajectory& trajectory() const;
  /// The training phases the method asked for.
  const std::vector<TrainingRequest>& training_phases() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

/// Builds the desired trajectory of the cell configuration `config` (as its episode would) and
/// checks that the arm can follow it: a figure-eight the inverse kinematics cannot reach, or a
/// joint path beyond the URDF's position limits, is an error in the trajectory's field.
/// @throws ConfigError naming `file` and "robot.figure_eight" (a figure-eight) or
///         "robot.amplitude" (joint sines), which the sweep parser reports at its robots[i].
void CheckTrajectory(const nlohmann::json& config, const std::string& file);

/// Makes the method of the cell configuration `config` on its robot, trajectory and load (no
/// simulation): what the sweep parser runs to find parameters that cannot work on a robot.
/// @throws ConfigError naming `file` and "method.params" (with the robot) when the method's
///         constructor rejects its parameters (std::invalid_argument).
void ProbeMethod(const nlohmann::json& config, const std::string& file,
                 const MethodRegistry& registry);

}  // namespace adb::harness
