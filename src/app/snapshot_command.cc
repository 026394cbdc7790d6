// `adaptbench snapshot`: one pose of a robot drawn with the offscreen renderer, for users who
// want a picture of an arm without running a sweep.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "app/commands.h"
#include "common/args.h"
#include "common/config_error.h"
#include "harness/episode_config.h"
#include "sim/payload.h"
#ifdef ADB_HAVE_RENDER
#include "render/image.h"
#include "render/renderer.h"
#include "render/scene.h"
#endif

namespace adb::app {
namespace {

void PrintHelp() {
  std::printf(
      "usage: adaptbench snapshot --robot NAME|URDF --out FILE.png [--q Q1,Q2,...]\n"
      "                           [--payload NAME|FILE]... [--width W] [--height H]\n"
      "                           [--supersample S] [--eye X,Y,Z] [--target X,Y,Z] [--fov DEG]\n"
      "                           [--assets DIR]\n\n"
      "Draws one pose of a robot offscreen (OSMesa) and writes it as a PNG file.\n\n"
      "options:\n"
      "  --robot R        a robot of assets/robots (arm3, iiwa14) or a URDF file\n"
      "  --out FILE       the PNG file to write (atomically)\n"
      "  --q LIST         joint angles [rad], comma-separated (default: the robot's q0)\n"
      "  --payload P      a payload of assets/payloads or a payload file; repeatable\n"
      "  --width W        image width [pixels] (default 800)\n"
      "  --height H       image height [pixels] (default 600)\n"
      "  --supersample S  anti-aliasing factor 1..4 (default 3)\n"
      "  --eye, --target  camera position and the point it looks at [m] (default: derived from\n"
      "                   the robot's size)\n"
      "  --fov DEG        vertical field of view (default 40)\n"
      "  --assets DIR     robots and payloads (default: $ADB_ASSETS, else the source tree's)\n\n"
      "exit status: 0 written, 1 rendering failed or is unavailable, 2 bad input.\n");
}

// comma-separated finite numbers
std::vector<double> ParseList(const std::string& option, const std::string& text) {
  std::vector<double> out;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    std::size_t used = 0;
    double v = 0.0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (item.empty() || used != item.size() || !std::isfinite(v)) {
      throw ConfigError("", option, "expected comma-separated numbers, got '" + text + "'");
    }
    out.push_back(v);
    begin = end + 1;
  }
  return out;
}

}  // namespace

int RunSnapshotCommand(Args args) {
  std::string robot_entry, out, assets, q_text, eye_text, target_text;
  std::vector<std::string> payloads;
  int width = 800, height = 600, supersample = 3;
  double fov = 0.0;
  ArgReader a(args, "snapshot");
  while (a.Next()) {
    if (a.Is("--help", "-h")) {
      PrintHelp();
      return 0;
    } else if (a.Is("--robot")) {
      robot_entry = a.Value();
    } else if (a.Is("--out")) {
      out = a.Value();
    } else if (a.Is("--q")) {
      q_text = a.Value();
    } else if (a.Is("--payload")) {
      payloads.push_back(a.Value());
    } else if (a.Is("--width")) {
      width = static_cast<int>(a.Integer(16, 4096));
    } else if (a.Is("--height")) {
      height = static_cast<int>(a.Integer(16, 4096));
    } else if (a.Is("--supersample")) {
      supersample = static_cast<int>(a.Integer(1, 4));
    } else if (a.Is("--eye")) {
      eye_text = a.Value();
    } else if (a.Is("--target")) {
      target_text = a.Value();
    } else if (a.Is("--fov")) {
      const std::vector<double> v = ParseList(a.arg(), a.Value());
      if (v.size() != 1 || v[0] <= 0.0 || v[0] >= 170.0) {
        throw ConfigError("", a.arg(), "expected one angle in (0, 170) degrees");
      }
      fov = v[0];
    } else if (a.Is("--assets")) {
      assets = a.Value();
    } else {
      a.Unknown();
    }
  }
  if (robot_entry.empty()) throw ConfigError("", "--robot", "required: the robot to draw");
  if (out.empty()) throw ConfigError("", "--out", "required: the PNG file to write");

  // the robot, its pose and payloads, validated before anything is drawn
  const std::filesystem::path assets_dir = AssetsDir(assets);
  const nlohmann::json robot = harness::ResolveRobotEntry(robot_entry, "", "--robot", assets_dir);
  const sim::ArmModel arm = harness::RobotModel(robot);
  std::vector<double> q = robot.at("q0").get<std::vector<double>>();
  if (!q_text.empty()) q = ParseList("--q", q_text);
  if (static_cast<int>(q.size()) != arm.nq) {
    throw ConfigError("", "--q",
                      "expected " + std::to_string(arm.nq) + " joint angles for " + arm.name +
                          ", got " + std::to_string(q.size()));
  }
  std::vector<sim::Payload> mounted;
  for (const std::string& p : payloads) {
    mounted.push_back(sim::AttachPayload(arm, sim::LoadPayloadSpec(p, assets_dir), p, "--payload"));
  }
  auto point = [](const std::string& option, const std::string& text) {
    const std::vector<double> v = ParseList(option, text);
    if (v.size() != 3) throw ConfigError("", option, "expected X,Y,Z, got '" + text + "'");
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
#ifdef ADB_HAVE_RENDER
  const render::ArmScene scene(arm);
  render::Camera camera = scene.DefaultCamera();
  if (!eye_text.empty()) camera.eye = point("--eye", eye_text);
  if (!target_text.empty()) camera.target = point("--target", target_text);
  if (fov > 0.0) camera.fov_deg = fov;
  if ((camera.eye - camera.target).norm() < 1e-6) {
    throw ConfigError("", "--eye", "the camera must not sit on its target");
  }
  camera.far = std::max(camera.far, 4.0 * (camera.eye - camera.target).norm() + 4.0 * scene.size());
  if (!render::RenderingAvailable()) {
    std::fprintf(stderr, "adaptbench snapshot: rendering is unavailable (no OSMesa context)\n");
    return 1;
  }
  const auto t0 = std::chrono::steady_clock::now();
  render::Renderer renderer(width, height, supersample);
  render::FrameState frame;
  frame.q = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
  frame.payloads = mounted;
  render::WritePng(out, renderer.Render(scene, frame, camera));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%s: %s, %dx%d pixels, drawn in %.3f s\n", out.c_str(), arm.name.c_str(), width,
              height, wall);
  return 0;
#else
  (void)point;
  (void)width;
  (void)height;
  (void)supersample;
  std::fprintf(stderr,
               "adaptbench snapshot: rendering is unavailable (built without OSMesa or libpng)\n");
  return 1;
#endif
}

}  // namespace adb::app
