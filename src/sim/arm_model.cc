#include "sim/arm_model.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "common/check.h"
#include "common/config_error.h"

namespace adb::sim {
namespace {

std::string Str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

Matrix3d Skew(const Vector3d& v) {
  Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace

int ArmModel::FindFrame(const std::string& frame_name) const {
  for (std::size_t i = 0; i < frames.size(); ++i) {
    if (frames[i].name == frame_name) return static_cast<int>(i);
  }
  return -1;
}

int ArmModel::FindLink(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  return -1;
}

void ArmModel::FrictionTorque(const Eigen::Ref<const Eigen::VectorXd>& qd,
                              Eigen::Ref<Eigen::VectorXd> tau_friction) const {
  ADB_CHECK_SIZE(qd.size(), nq);
  ADB_CHECK_SIZE(tau_friction.size(), nq);
  for (int i = 0; i < nq; ++i) {
    const JointModel& j = joints[i];
    tau_friction[i] = j.damping * qd[i] + j.friction * std::tanh(qd[i] / coulomb_velocity_scale);
  }
}

void ValidateInertia(const SpatialInertia& inertia, const std::string& file,
                     const std::string& where, bool allow_zero_mass) {
  if (!std::isfinite(inertia.mass) || inertia.mass < 0.0 ||
      (!allow_zero_mass && inertia.mass == 0.0)) {
    throw ConfigError(file, where + ".mass",
                      std::string("must be ") + (allow_zero_mass ? ">= 0" : "> 0") + ", got " +
                          Str(inertia.mass));
  }
  if (!inertia.com.allFinite()) throw ConfigError(file, where + ".com", "must be finite");
  const Matrix3d& I = inertia.inertia;
  if (!I.allFinite()) throw ConfigError(file, where + ".inertia", "must be finite");
  const double scale = std::max(1e-12, I.cwiseAbs().maxCoeff());
  if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw ConfigError(file, where + ".inertia", "is not symmetric");
  }
  // a point mass (no rotational inertia) is fine for a payload
  if (allow_zero_mass && I.cwiseAbs().maxCoeff() == 0.0) return;
  // principal moments must be positive and satisfy the triangle inequality
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(I, Eigen::EigenvaluesOnly);
  const Vector3d e = eig.eigenvalues();
  if (e.minCoeff() <= 0.0) {
    throw ConfigError(file, where + ".inertia",
                      "is not positive definite (principal moments " + Str(e[0]) + ", " +
                          Str(e[1]) + ", " + Str(e[2]) + ")");
  }
  const double tol = 1e-9 * e.maxCoeff();
  if (e[0] + e[1] < e[2] - tol) {
    throw ConfigError(file, where + ".inertia",
                      "violates the triangle inequality of principal moments (" + Str(e[0]) +
                          " + " + Str(e[1]) + " < " + Str(e[2]) + ")");
  }
}

void ValidateArmModel(const ArmModel& model) {
  const std::string& file = model.source;
  if (model.nq <= 0) throw ConfigError(file, "robot", "has no actuated joints");
  if (model.nq > kMaxDof) {
    throw ConfigError(file, "robot",
                      "has " + std::to_string(model.nq) + " actuated joints, at most " +
                          std::to_string(kMaxDof) + " are supported");
  }
  ADB_THROW_UNLESS(static_cast<int>(model.joints.size()) == model.nq);
  ADB_THROW_UNLESS(static_cast<int>(model.links.size()) == model.nq);
  for (int i = 0; i < model.nq; ++i) {
    const JointModel& j = model.joints[i];
    const std::string where = "joint '" + j.name + "'";
    if (std::abs(j.axis.norm() - 1.0) > 1e-9)
      throw ConfigError(file, where + ".axis", "is not a unit vector");
    if (!(j.lower < j.upper)) {
      throw ConfigError(file, where + ".limit",
                        "lower (" + Str(j.lower) + ") must be below upper (" + Str(j.upper) + ")");
    }
    if (!(j.velocity_limit > 0.0))
      throw ConfigError(file, where + ".limit.velocity", "must be > 0");
    if (!(j.effort_limit > 0.0)) throw ConfigError(file, where + ".limit.effort", "must be > 0");
    if (!(j.damping >= 0.0))
      throw ConfigError(file, where + ".dynamics.damping", "must be >= 0, got " + Str(j.damping));
    if (!(j.friction >= 0.0))
      throw ConfigError(file, where + ".dynamics.friction", "must be >= 0, got " + Str(j.friction));
    ValidateInertia(model.links[i].inertia, file, "link '" + model.links[i].name + "'.inertial",
                    false);
  }
  if (!(model.coulomb_velocity_scale > 0.0)) {
    throw ConfigError(file, "coulomb_velocity_scale", "must be > 0");
  }
}

Vector10d InertialParameters(const SpatialInertia& in) {
  const double m = in.mass;
  const Vector3d& c = in.com;
  // parallel axis: I_o = I_c + m (|c|^2 1 - c c^T) = I_c - m [c]x [c]x
  const Matrix3d Io = in.inertia - m * Skew(c) * Skew(c);
  Vector10d pi;
  pi << m, m * c.x(), m * c.y(), m * c.z(), Io(0, 0), Io(0, 1), Io(0, 2), Io(1, 1), Io(1, 2),
      Io(2, 2);
  return pi;
}

SpatialInertia FromInertialParameters(const Vector10d& pi) {
  ADB_THROW_UNLESS_MSG(pi[0] > 0.0, "mass must be positive");
  SpatialInertia out;
  out.mass = pi[0];
  out.com = pi.segment<3>(1) / pi[0];
  Matrix3d Io;
  Io << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  out.inertia = Io + out.mass * Skew(out.com) * Skew(out.com);
  return out;
}

SpatialInertia TransformInertia(const SpatialInertia& in, const Isometry3d& X_LF) {
  SpatialInertia out;
  out.mass = in.mass;
  out.com = X_LF * in.com;
  const Matrix3d R = X_LF.rotation();
  out.inertia = R * in.inertia * R.transpose();
  return out;
}

SpatialInertia CombineInertia(const SpatialInertia& a, const SpatialInertia& b) {
  const double m = a.mass + b.mass;
  if (m <= 0.0) return SpatialInertia{};
  SpatialInertia out;
  out.mass = m;
  out.com = (a.mass * a.com + b.mass * b.com) / m;
  const Vector3d da = a.com - out.com, db = b.com - out.com;
  out.inertia = a.inertia - a.mass * Skew(da) * Skew(da) + b.inertia - b.mass * Skew(db) * Skew(db);
  return out;
}

}  // namespace adb::sim
