#pragma once

/// @file
/// The harness's snapshots drawn by the offscreen renderer: a SnapshotWriter (harness/snapshots.h)
/// that writes `DIR/snapshots/<cell-id>/<nn>_<label>.png` per frame and
/// `DIR/snapshots/<cell-id>/filmstrip.png`, each atomically.

#include <filesystem>
#include <string>

#include "harness/snapshots.h"
#include "render/scene.h"

namespace adb::render {

/// The scene's default camera with the overrides `settings` give for robot `robot_label`.
Camera SnapshotCameraFor(const ArmScene& scene, const harness::SnapshotSettings& settings,
                         const std::string& robot_label);

/// A writer that draws with `settings`' size and supersampling into `out_dir`. The cell's
/// snapshot directory is emptied first, so a re-run leaves no frames of an earlier attempt.
/// `settings` must outlive the writer.
harness::SnapshotWriter MakeSnapshotWriter(const harness::SnapshotSettings& settings,
                                           const std::filesystem::path& out_dir);

}  // namespace adb::render
