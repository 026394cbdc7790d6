#include "render/scene.h"

#include <algorithm>
#include <cmath>

#include "sim/dynamics.h"

namespace adb::render {

Eigen::Matrix4d ViewMatrix(const Camera& camera) {
  const Eigen::Vector3d f = (camera.target - camera.eye).normalized();
  const Eigen::Vector3d s = f.cross(camera.up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d v = Eigen::Matrix4d::Identity();
  v.block<1, 3>(0, 0) = s.transpose();
  v.block<1, 3>(1, 0) = u.transpose();
  v.block<1, 3>(2, 0) = -f.transpose();
  v(0, 3) = -s.dot(camera.eye);
  v(1, 3) = -u.dot(camera.eye);
  v(2, 3) = f.dot(camera.eye);
  return v;
}

Eigen::Matrix4d ProjectionMatrix(const Camera& camera, double aspect) {
  const double t = 1.0 / std::tan(0.5 * camera.fov_deg * 3.141592653589793 / 180.0);
  const double n = camera.near, f = camera.far;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (f + n) / (n - f);
  p(2, 3) = 2.0 * f * n / (n - f);
  p(3, 2) = -1.0;
  return p;
}

Eigen::Vector3d ProjectToPixel(const Camera& camera, int width, int height,
                               const Eigen::Vector3d& p) {
  const Eigen::Vector4d clip = ProjectionMatrix(camera, static_cast<double>(width) / height) *
                               ViewMatrix(camera) * p.homogeneous();
  const Eigen::Vector3d ndc = clip.head<3>() / clip.w();
  return Eigen::Vector3d(0.5 * (ndc.x() + 1.0) * width, 0.5 * (1.0 - ndc.y()) * height,
                         clip.w() > 0.0 ? 0.5 * (ndc.z() + 1.0) : -1.0);
}

ArmScene::ArmScene(const sim::ArmModel& model) : model_(model) {
  const int n = model.nq;
  auto add = [&](int link, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    if ((b - a).norm() > 1e-6) segments_.push_back(Segment{link, a, b});
  };
  if (n > 0) add(-1, Eigen::Vector3d::Zero(), model.joints[0].X_PJ.translation());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d end = i + 1 < n ? Eigen::Vector3d(model.joints[i + 1].X_PJ.translation())
                                          : Eigen::Vector3d(model.X_LE.translation());
    add(i, Eigen::Vector3d::Zero(), end);
  }
  double length = 0.0;
  for (const Segment& s : segments_) length += (s.b - s.a).norm();
  size_ = std::max(length, 0.1);
  link_radius_ = 0.04 * size_;
  floor_half_width_ = 1.6 * size_;
  // a grid of 1, 2 or 5 times a power of ten, about a fifth of the arm
  const double raw = size_ / 5.0;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  grid_spacing_ = raw / decade < 2.0 ? decade : (raw / decade < 5.0 ? 2.0 * decade : 5.0 * decade);
  // the camera looks at the middle of the arm stretched out at q = 0
  if (n > 0) {
    sim::DynamicsData data(model);
    std::vector<Eigen::Isometry3d> X_WL;
    sim::LinkPoses(model, &data, Eigen::VectorXd::Zero(n), &X_WL);
    Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
    for (const Segment& s : segments_) {
      const Eigen::Isometry3d X = s.link < 0 ? Eigen::Isometry3d::Identity() : X_WL[s.link];
      for (const Eigen::Vector3d& p : {X * s.a, X * s.b}) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    center_ = 0.5 * (lo + hi);
  }
}

Camera ArmScene::DefaultCamera() const {
  Camera c;
  c.target = Eigen::Vector3d(0.6 * center_.x(), 0.6 * center_.y(),
                             std::clamp(center_.z(), 0.2 * size_, 0.4 * size_));
  const double azimuth = -50.0 * 3.141592653589793 / 180.0;  // from +x towards -y
  const double elevation = 22.0 * 3.141592653589793 / 180.0;
  const double distance = 2.2 * size_;
  c.eye = c.target + distance * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                                std::cos(elevation) * std::sin(azimuth),
                                                std::sin(elevation));
  c.fov_deg = 40.0;
  c.near = 0.05 * size_;
  c.far = 20.0 * size_;
  return c;
}

double PayloadCubeEdge(double mass) { return mass > 0.0 ? std::cbrt(mass / 1000.0) : 0.0; }

}  // namespace adb::render
