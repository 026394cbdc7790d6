#pragma once

/// @file
/// The offscreen renderer: OpenGL through OSMesa (Mesa's llvmpipe on the CPU, no X server, no
/// window), legacy fixed-function pipeline. OSMesa has no multisample buffer, so a frame is
/// drawn `supersample` times larger in each direction and box-filtered down; OSMesa's buffer is
/// bottom-up and the image is returned top-down.

#include <cstdint>
#include <vector>

#include "render/image.h"
#include "render/scene.h"

namespace adb::render {

/// Whether an OSMesa context can be created in this process (checked once).
bool RenderingAvailable();

/// Draws frames of `width` x `height` pixels. One renderer owns one OSMesa context and its
/// buffers; frames of all renderers of a process are drawn one at a time (a process-wide lock),
/// so renderers may live in several threads.
class Renderer {
 public:
  /// @throws std::invalid_argument for sizes outside [1, 4096] or `supersample` outside [1, 4];
  ///         std::runtime_error if OSMesa cannot create a context.
  Renderer(int width, int height, int supersample = 3);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

  /// The arm of `scene` in the state `frame` seen by `camera`: sky, floor with grid and the
  /// arm's shadow, links, joints, payloads, then the trails.
  /// @throws std::invalid_argument if `frame.q` does not have the arm's nq entries.
  Image Render(const ArmScene& scene, const FrameState& frame, const Camera& camera);

 private:
  int width_, height_, supersample_;
  void* context_ = nullptr;           // OSMesaContext
  std::vector<std::uint8_t> buffer_;  // RGBA, (width supersample) x (height supersample), bottom-up
};

}  // namespace adb::render
