#pragma once

/// @file
/// Snapshots of the arm at chosen moments of selected cells: the sweep's `snapshots` settings,
/// which cells they select, and the frames the episode runner captures for a renderer to draw.
/// The harness only captures states (it never draws and needs no OpenGL); a SnapshotWriter
/// supplied by the caller (render/cell_snapshots.h) turns them into PNG files. Capturing reads
/// the simulation and never changes it: a cell's numbers are the same with and without it.
///
/// The sweep file's top-level `snapshots` object (every key optional):
/// ```
/// {"at": ["start", "end_of_learning", "switch", "end"],   // the moments (default: all four)
///  "robots": [...], "methods": [...], "loads": [...], "noise": [...], "seeds": [...],
///  "cells": ["<cell id>", ...],      // filters: a cell is drawn when it matches every filter
///                                    // given (labels as in results; a method by label or name)
///  "width": 640, "height": 480,      // pixels of one snapshot
///  "supersample": 3,                 // anti-aliasing: drawn this many times larger, filtered down
///  "max_switches": 6,                // at most this many "switch" snapshots per cell
///  "filmstrip_height": 180,          // pixels of the filmstrip's row of thumbnails
///  "cameras": {"<robot label>": {"eye": [x, y, z], "target": [x, y, z], "fov": 40}}}
/// ```
/// Moments: `start` the first step of the test episode, `end_of_learning` the step at which the
/// feed-forward switches on (after `episode.pd_iterations`; none when that is 0 or covers the
/// whole episode), `switch` each context switch of the load schedule, `end` the state after the
/// last step.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "harness/cell.h"
#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::harness {

struct SweepCell;
class SweepGrid;

/// A camera placement given in the sweep file; unset parts keep the robot's default.
struct SnapshotCamera {
  std::optional<Eigen::Vector3d> eye, target;  // [m]
  std::optional<double> fov_deg;               // vertical field of view [deg]
};

/// The parsed `snapshots` object.
struct SnapshotSettings {
  std::vector<std::string> at = {"start", "end_of_learning", "switch", "end"};
  std::vector<std::string> robots, methods, loads, noise, cells;  // empty: any
  std::vector<std::uint64_t> seeds;                               // empty: any
  int width = 640;
  int height = 480;
  int supersample = 3;
  int max_switches = 6;
  int filmstrip_height = 180;
  std::vector<std::pair<std::string, SnapshotCamera>> cameras;  // by robot label

  bool Takes(const std::string& moment) const;
  /// The camera given for robot `label`, or null.
  const SnapshotCamera* CameraFor(const std::string& label) const;
};

/// Parses and validates the sweep's `snapshots` object at `path` of `file`. Filter values must
/// name a label (or id, seed) of some cell of `cells`, the sweep's grid.
/// @throws std::exception (ConfigError) naming the file and the JSON path of the bad field.
SnapshotSettings ParseSnapshotSettings(const nlohmann::json& j, const std::string& file,
                                       const std::string& path, const SweepGrid& cells);

/// Whether `settings` select `cell` for snapshots.
bool SnapshotSelects(const SnapshotSettings& settings, const SweepCell& cell);

/// The state of the arm at one moment, as captured during an episode.
struct SnapshotFrame {
  std::string label;                          // "start" | "end_of_learning" | "switch" | "end"
  double t = 0.0;                             // time in the test episode [s]
  int iteration = 0;                          // trajectory period of the test episode
  Eigen::VectorXd q;                          // true joint angles [rad]
  std::vector<sim::Payload> payloads;         // mounted at that moment
  std::vector<Eigen::Vector3d> desired_path;  // one period of the desired end-effector path [m]
  std::vector<Eigen::Vector3d> actual_path;   // the end effector over the last period [m]
};

/// What a writer made of a cell's frames.
struct SnapshotFiles {
  /// [{"file": "snapshots/<cell-id>/<nn>_<label>.png", "t", "label", "iteration"}]
  nlohmann::json snapshots = nlohmann::json::array();
  std::string filmstrip;  // "snapshots/<cell-id>/filmstrip.png", or empty
  double wall_s = 0.0;    // time spent drawing and writing [s]
};

/// Draws and writes the frames of one cell. May throw for I/O errors.
using SnapshotWriter = std::function<SnapshotFiles(const CellSpec& cell, const sim::ArmModel& arm,
                                                   const std::vector<SnapshotFrame>& frames)>;

}  // namespace adb::harness
