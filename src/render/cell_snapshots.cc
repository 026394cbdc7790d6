#include "render/cell_snapshots.h"

#include <chrono>
#include <cstdio>

#include "harness/episode_config.h"
#include "render/image.h"
#include "render/renderer.h"

namespace adb::render {

namespace fs = std::filesystem;

Camera SnapshotCameraFor(const ArmScene& scene, const harness::SnapshotSettings& settings,
                         const std::string& robot_label) {
  Camera camera = scene.DefaultCamera();
  if (const harness::SnapshotCamera* c = settings.CameraFor(robot_label)) {
    if (c->eye) camera.eye = *c->eye;
    if (c->target) camera.target = *c->target;
    if (c->fov_deg) camera.fov_deg = *c->fov_deg;
    const double distance = (camera.eye - camera.target).norm();
    camera.far = std::max(camera.far, 4.0 * distance + 4.0 * scene.size());
  }
  return camera;
}

harness::SnapshotWriter MakeSnapshotWriter(const harness::SnapshotSettings& settings,
                                           const fs::path& out_dir) {
  return [&settings, out_dir](const harness::CellSpec& cell, const sim::ArmModel& arm,
                              const std::vector<harness::SnapshotFrame>& frames) {
    const auto t0 = std::chrono::steady_clock::now();
    harness::SnapshotFiles files;
    const std::string rel = "snapshots/" + cell.id + "/";
    const fs::path dir = out_dir / "snapshots" / cell.id;
    fs::remove_all(dir);
    fs::create_directories(dir);
    const ArmScene scene(arm);
    const Camera camera =
        SnapshotCameraFor(scene, settings, harness::EntryLabel(cell.config.at("robot")));
    Renderer renderer(settings.width, settings.height, settings.supersample);
    std::vector<Image> images;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const harness::SnapshotFrame& f = frames[i];
      FrameState state{f.q, f.payloads, f.desired_path, f.actual_path};
      images.push_back(renderer.Render(scene, state, camera));
      char name[64];
      std::snprintf(name, sizeof name, "%02zu_%s.png", i, f.label.c_str());
      WritePng(dir / name, images.back());
      files.snapshots.push_back(
          {{"file", rel + name}, {"t", f.t}, {"label", f.label}, {"iteration", f.iteration}});
    }
    if (!images.empty()) {
      WritePng(dir / "filmstrip.png", Filmstrip(images, settings.filmstrip_height));
      files.filmstrip = rel + "filmstrip.png";
    }
    files.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return files;
  };
}

}  // namespace adb::render
