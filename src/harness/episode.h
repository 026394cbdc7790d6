#pragma once

/// @file
/// Runs one cell: builds the robot, the plant, the sensors, the trajectory and the method from
/// the cell's canonical configuration, runs the labeled training phases the method asks for,
/// then the test episode, and measures every metric (see metrics.h).

#include "harness/cell.h"
#include "harness/method.h"
#include "harness/snapshots.h"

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

}  // namespace adb::harness
