#pragma once

/// @file
/// What the renderer draws: the immutable scene of one robot (its links as capsules between
/// joint origins, joint markers, the pedestal, the floor, colours and a default camera derived
/// from the robot's size), the per-frame state (joint angles, mounted payloads, end-effector
/// trails), and the camera with its matrices, so that tests can project world points to pixels.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::render {

/// A linear RGB colour, components in [0, 1].
struct Color {
  float r = 0.0f, g = 0.0f, b = 0.0f;
};

/// A pinhole camera looking from `eye` at `target`; `up` is the world direction shown upwards.
struct Camera {
  Eigen::Vector3d eye = Eigen::Vector3d(3.0, -3.0, 2.0);  // [m]
  Eigen::Vector3d target = Eigen::Vector3d::Zero();       // [m]
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double fov_deg = 40.0;  // vertical field of view [deg]
  double near = 0.02;     // clip planes [m]
  double far = 100.0;
};

/// The world-to-eye transform (OpenGL convention: the camera looks along -z, y up).
Eigen::Matrix4d ViewMatrix(const Camera& camera);

/// The perspective projection (OpenGL clip space) for images of `aspect` = width / height.
Eigen::Matrix4d ProjectionMatrix(const Camera& camera, double aspect);

/// Where the world point `p` appears in a `width` x `height` image: x to the right and y
/// downwards from the top-left corner [pixels], z the window depth in [0, 1]. Points behind the
/// camera get z outside [0, 1].
Eigen::Vector3d ProjectToPixel(const Camera& camera, int width, int height,
                               const Eigen::Vector3d& p);

/// A straight piece of an arm drawn as a capsule, in the frame of moving link `link`
/// (-1: the base, i.e. the world frame).
struct Segment {
  int link = -1;
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d b = Eigen::Vector3d::Zero();  // [m]
};

/// The colours of a scene.
struct Palette {
  Color sky_top{0.80f, 0.86f, 0.93f};
  Color sky_horizon{0.97f, 0.97f, 0.98f};
  Color floor{0.88f, 0.88f, 0.86f};
  Color grid{0.68f, 0.69f, 0.70f};
  Color link{0.96f, 0.48f, 0.08f};
  Color joint{0.22f, 0.24f, 0.27f};
  Color pedestal{0.35f, 0.37f, 0.40f};
  Color payload{0.16f, 0.62f, 0.36f};
  Color desired_path{0.12f, 0.32f, 0.86f};
  Color actual_path{0.84f, 0.08f, 0.30f};
};

/// The immutable description of one robot's scene, built once from its model.
class ArmScene {
 public:
  explicit ArmScene(const sim::ArmModel& model);

  const sim::ArmModel& model() const { return model_; }
  /// The arm's size: the summed lengths of its segments, from the base to the end effector [m].
  double size() const { return size_; }
  /// The radius of the link capsules [m]; joints, pedestal and grid scale with it.
  double link_radius() const { return link_radius_; }
  /// The capsules of the arm: the base to joint 1, then each link to the next joint's origin,
  /// the last link to the end effector. Zero-length pieces are left out.
  const std::vector<Segment>& segments() const { return segments_; }
  /// The half width of the square floor around the base [m] and its grid spacing [m].
  double floor_half_width() const { return floor_half_width_; }
  double grid_spacing() const { return grid_spacing_; }
  /// A camera that frames the whole workspace from the front right and above, aimed near the
  /// middle of the arm at q = 0 and set back in proportion to its size; the same for every frame
  /// of a robot.
  Camera DefaultCamera() const;

  Palette palette;

 private:
  sim::ArmModel model_;
  std::vector<Segment> segments_;
  double size_ = 1.0;
  double link_radius_ = 0.05;
  double floor_half_width_ = 2.0;
  double grid_spacing_ = 0.25;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();  // of the arm's bounding box at q = 0
};

/// What changes from frame to frame.
struct FrameState {
  Eigen::VectorXd q;                          // joint angles (nq) [rad]
  std::vector<sim::Payload> payloads;         // mounted payloads, drawn as cubes sized by mass
  std::vector<Eigen::Vector3d> desired_path;  // end-effector path to follow, world frame [m]
  std::vector<Eigen::Vector3d> actual_path;   // end-effector path travelled, world frame [m]
};

/// The edge of the cube that stands for a payload of `mass`: a solid of water's density
/// (1000 kg/m^3) [m]; 1 kg gives 0.1 m.
double PayloadCubeEdge(double mass);

}  // namespace adb::render
