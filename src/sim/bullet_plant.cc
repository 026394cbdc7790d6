#include "sim/bullet_plant.h"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLink.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "common/check.h"

#ifndef BT_USE_DOUBLE_PRECISION
#error "adaptbench simulates in double precision: link through the adb::bullet target"
#endif

namespace adb::sim {
namespace {

btVector3 ToBt(const Vector3d& v) { return btVector3(v.x(), v.y(), v.z()); }

// the quaternion Bullet calls rotParentToThis for a child frame whose axes, in the parent
// frame, are the columns of R_PC: it maps parent coordinates to child coordinates
btQuaternion RotParentToThis(const Matrix3d& R_PC) {
  const Eigen::Quaterniond q(R_PC.transpose());
  return btQuaternion(q.x(), q.y(), q.z(), q.w());
}

// principal axes (columns, a proper rotation) and moments of an inertia about the COM
void Principal(const Matrix3d& I, Matrix3d* R, Vector3d* moments) {
  if (I.cwiseAbs().maxCoeff() == 0.0) {
    R->setIdentity();
    moments->setZero();
    return;
  }
  Eigen::SelfAdjointEigenSolver<Matrix3d> eig(I);
  *R = eig.eigenvectors();
  if (R->determinant() < 0.0) R->col(2) *= -1.0;
  *moments = eig.eigenvalues().cwiseMax(0.0);
}

}  // namespace

struct BulletPlant::Impl {
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  btMultiBodyDynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  std::unique_ptr<btMultiBody> body;
  std::vector<int> link_index;  // Bullet link of moving link i (nq)
  std::vector<int> slot_index;  // Bullet link of the payload slot of moving link i, or -1 (nq)
  std::vector<Matrix3d> R_LB;   // principal frame of moving link i in its link frame (nq)

  ~Impl() {
    if (body) world.removeMultiBody(body.get());
  }
};

BulletPlant::BulletPlant(const ArmModel& model, const PlantOptions& options)
    : model_(model), options_(options), nq_(model.nq), impl_(std::make_unique<Impl>()) {
  ADB_THROW_UNLESS_MSG(options.dt > 0.0 && std::isfinite(options.dt), "dt must be > 0");
  ADB_THROW_UNLESS(nq_ > 0 && nq_ <= kMaxDof);
  Impl& im = *impl_;
  std::vector<bool> has_slot(nq_, options.payload_links.empty());
  for (const int l : options.payload_links) {
    ADB_THROW_UNLESS_MSG(l >= 0 && l < nq_, "payload link index out of range");
    has_slot[l] = true;
  }
  int n_bullet = nq_;
  for (int i = 0; i < nq_; ++i) n_bullet += has_slot[i] ? 1 : 0;

  // a fixed base at the world origin; links follow their parents in Bullet's order
  im.body = std::make_unique<btMultiBody>(n_bullet, 0.0, btVector3(0, 0, 0), true, false);
  btMultiBody& mb = *im.body;
  mb.setBaseWorldTransform(btTransform::getIdentity());
  im.link_index.assign(nq_, -1);
  im.slot_index.assign(nq_, -1);
  im.R_LB.resize(nq_);
  int next = 0;
  for (int i = 0; i < nq_; ++i) {
    const JointModel& j = model.joints[i];
    const SpatialInertia& in = model.links[i].inertia;
    Vector3d moments;
    Principal(in.inertia, &im.R_LB[i], &moments);
    const Matrix3d& R_LB = im.R_LB[i];
    // parent: the base (its frame is the world) or the previous link's principal frame
    Matrix3d R_BpLp = Matrix3d::Identity();
    Vector3d com_p = Vector3d::Zero();
    int parent = -1;
    if (i > 0) {
      R_BpLp = im.R_LB[i - 1].transpose();
      com_p = model.links[i - 1].inertia.com;
      parent = im.link_index[i - 1];
    }
    const Matrix3d R_BpBi = R_BpLp * j.X_PJ.linear() * R_LB;
    const Vector3d parent_com_to_pivot = R_BpLp * (j.X_PJ.translation() - com_p);
    const Vector3d pivot_to_com = R_LB.transpose() * in.com;
    const Vector3d axis = R_LB.transpose() * j.axis;
    im.link_index[i] = next;
    mb.setupRevolute(next, in.mass, ToBt(moments), parent, RotParentToThis(R_BpBi), ToBt(axis),
                     ToBt(parent_com_to_pivot), ToBt(pivot_to_com), true);
    ++next;
    if (has_slot[i]) {
      // an empty payload slot: massless, at the link's COM
      im.slot_index[i] = next;
      mb.setupFixed(next, 0.0, btVector3(0, 0, 0), im.link_index[i], btQuaternion::getIdentity(),
                    btVector3(0, 0, 0), btVector3(0, 0, 0), true);
      ++next;
    }
  }
  mb.finalizeMultiDof();
  // undo the defaults that distort torque control
  mb.setLinearDamping(0.0);
  mb.setAngularDamping(0.0);
  mb.setMaxCoordinateVelocity(options.max_coordinate_velocity);
  mb.setUseGyroTerm(true);
  mb.setCanSleep(false);
  mb.setHasSelfCollision(false);
  mb.useRK4Integration(options.rk4);
  im.world.setGravity(ToBt(model.gravity));
  im.world.addMultiBody(&mb);

  q_ = VectorUpTo7d::Zero(nq_);
  qd_ = VectorUpTo7d::Zero(nq_);
  qdd_ = VectorUpTo7d::Zero(nq_);
  tau_friction_ = VectorUpTo7d::Zero(nq_);
  Reset(q_, qd_);
}

BulletPlant::~BulletPlant() = default;

void BulletPlant::Reset(const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qd) {
  ADB_CHECK_SIZE(q.size(), nq_);
  ADB_CHECK_SIZE(qd.size(), nq_);
  btMultiBody& mb = *impl_->body;
  for (int i = 0; i < nq_; ++i) {
    mb.setJointPos(impl_->link_index[i], q[i]);
    mb.setJointVel(impl_->link_index[i], qd[i]);
  }
  for (int l = 0; l < mb.getNumLinks(); ++l) mb.getLink(l).updateCacheMultiDof();
  mb.clearForcesAndTorques();
  time_ = 0.0;
  qdd_.setZero();
  for (int& w : warnings_) w = 0;
  ReadState();
}

void BulletPlant::SetPayloads(const std::vector<Payload>& payloads) {
  Impl& im = *impl_;
  btMultiBody& mb = *im.body;
  for (const Payload& p : payloads) {
    ADB_THROW_UNLESS_MSG(p.link >= 0 && p.link < nq_, "payload link index out of range");
    if (im.slot_index[p.link] < 0) {
      throw std::invalid_argument("payload '" + p.name + "' sits on link '" +
                                  model_.links[p.link].name +
                                  "', which has no payload slot in this plant");
    }
  }
  payloads_ = payloads;
  for (int i = 0; i < nq_; ++i) {
    const int s = im.slot_index[i];
    if (s < 0) continue;
    // the slot's frame: principal axes of the summed payload, at its COM
    const SpatialInertia in = PayloadOnLink(payloads, i);
    Matrix3d R_LP;
    Vector3d moments;
    Principal(in.inertia, &R_LP, &moments);
    const Matrix3d R_BP = im.R_LB[i].transpose() * R_LP;
    const Vector3d offset = im.R_LB[i].transpose() * (in.com - model_.links[i].inertia.com);
    btMultibodyLink& link = mb.getLink(s);
    link.m_mass = in.mass;
    link.m_inertiaLocal = ToBt(moments);
    link.m_zeroRotParentToThis = RotParentToThis(R_BP);
    link.m_eVector = in.mass > 0.0 ? ToBt(offset) : btVector3(0, 0, 0);
    link.m_dVector = btVector3(0, 0, 0);
    link.updateCacheMultiDof();
  }
}

void BulletPlant::Step(const Eigen::Ref<const Eigen::VectorXd>& tau) {
  ADB_CHECK_SIZE(tau.size(), nq_);
  Impl& im = *impl_;
  btMultiBody& mb = *im.body;
  if (!tau.allFinite()) {
    ++warnings_[kNonFiniteTorque];
    return;
  }
  // friction opposes the motor torque, evaluated at the velocity at the start of the step
  model_.FrictionTorque(qd_, tau_friction_);
  mb.clearForcesAndTorques();
  for (int i = 0; i < nq_; ++i) mb.addJointTorque(im.link_index[i], tau[i] - tau_friction_[i]);
  const VectorUpTo7d qd_before = qd_;
  im.world.stepSimulation(options_.dt, 0, options_.dt);
  time_ += options_.dt;
  ReadState();
  qdd_.noalias() = (qd_ - qd_before) / options_.dt;
}

void BulletPlant::ReadState() {
  const btMultiBody& mb = *impl_->body;
  for (int i = 0; i < nq_; ++i) {
    q_[i] = mb.getJointPos(impl_->link_index[i]);
    qd_[i] = mb.getJointVel(impl_->link_index[i]);
  }
  if (!q_.allFinite() || !qd_.allFinite()) ++warnings_[kNonFiniteState];
}

}  // namespace adb::sim
