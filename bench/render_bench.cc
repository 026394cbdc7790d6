// The offscreen renderer's cost: one snapshot of each arm at the harness's default size, with
// the context reused (frames of one cell) and created per frame (a cell with one snapshot).

#include <benchmark/benchmark.h>

#include "common/build_info.h"
#include "render/renderer.h"
#include "render/scene.h"
#include "sim/urdf_loader.h"

namespace {

adb::sim::ArmModel Robot(int which) {
  return adb::sim::LoadArmModel(std::string(adb::build::SourceDir()) + "/assets/robots/" +
                                (which == 0 ? "arm3.urdf" : "iiwa14.urdf"));
}

void BM_RenderFrame(benchmark::State& state) {
  const adb::render::ArmScene scene(Robot(static_cast<int>(state.range(0))));
  adb::render::Renderer renderer(640, 480, static_cast<int>(state.range(1)));
  adb::render::FrameState frame;
  frame.q = Eigen::VectorXd::Constant(scene.model().nq, 0.3);
  renderer.Render(scene, frame, scene.DefaultCamera());  // the first frame compiles the pipeline
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.Render(scene, frame, scene.DefaultCamera()));
  }
}
BENCHMARK(BM_RenderFrame)
    ->ArgNames({"iiwa", "supersample"})
    ->Args({0, 3})
    ->Args({1, 3})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond);

void BM_RenderWithNewContext(benchmark::State& state) {
  const adb::render::ArmScene scene(Robot(1));
  adb::render::FrameState frame;
  frame.q = Eigen::VectorXd::Constant(scene.model().nq, 0.3);
  for (auto _ : state) {
    adb::render::Renderer renderer(640, 480, 3);
    benchmark::DoNotOptimize(renderer.Render(scene, frame, scene.DefaultCamera()));
  }
}
BENCHMARK(BM_RenderWithNewContext)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
