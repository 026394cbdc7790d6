#include "sim/dynamics.h"

#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "common/check.h"

namespace adb::sim {
namespace {

KDL::Vector ToKdl(const Vector3d& v) { return KDL::Vector(v.x(), v.y(), v.z()); }

KDL::Frame ToKdl(const Isometry3d& X) {
  const Matrix3d& R = X.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0),
                                  R(2, 1), R(2, 2)),
                    ToKdl(X.translation()));
}

Isometry3d FromKdl(const KDL::Frame& F) {
  Isometry3d X = Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = F.M(r, c);
    X.translation()[r] = F.p[r];
  }
  return X;
}

KDL::RigidBodyInertia ToKdl(const SpatialInertia& in) {
  const Matrix3d& I = in.inertia;
  return KDL::RigidBodyInertia(
      in.mass, ToKdl(in.com),
      KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
}

// the inertia with ten parameters pi about the link origin, as KDL stores it; valid for m > 0
KDL::RigidBodyInertia FromParameters(const Vector10d& pi) {
  const double m = pi[0];
  const Vector3d c = pi.segment<3>(1) / m;
  // I_c = I_o - m (|c|^2 1 - c c^T)
  Matrix3d Io;
  Io << pi[4], pi[5], pi[6], pi[5], pi[7], pi[8], pi[6], pi[8], pi[9];
  const Matrix3d Ic = Io - m * (c.squaredNorm() * Matrix3d::Identity() - c * c.transpose());
  return KDL::RigidBodyInertia(
      m, ToKdl(c),
      KDL::RotationalInertia(Ic(0, 0), Ic(1, 1), Ic(2, 2), Ic(0, 1), Ic(0, 2), Ic(1, 2)));
}

// a KDL chain of the arm: one segment per moving link plus a fixed end-effector segment
KDL::Chain BuildChain(const ArmModel& model, bool with_inertia) {
  KDL::Chain chain;
  for (int i = 0; i < model.nq; ++i) {
    const JointModel& j = model.joints[i];
    const KDL::Frame F_PJ = ToKdl(j.X_PJ);
    const KDL::Joint joint(j.name, F_PJ.p, F_PJ.M * ToKdl(j.axis), KDL::Joint::RotAxis);
    const KDL::RigidBodyInertia I =
        with_inertia ? ToKdl(model.links[i].inertia) : KDL::RigidBodyInertia::Zero();
    chain.addSegment(KDL::Segment(model.links[i].name, joint, F_PJ, I));
  }
  chain.addSegment(KDL::Segment("end_effector", KDL::Joint(KDL::Joint::Fixed), ToKdl(model.X_LE)));
  return chain;
}

}  // namespace

struct DynamicsData::Impl {
  explicit Impl(const ArmModel& model)
      : chain(BuildChain(model, true)),
        probe_chain(BuildChain(model, false)),
        id(chain, ToKdl(model.gravity)),
        probe_id(probe_chain, ToKdl(model.gravity)),
        fk(chain),
        jac(chain),
        dyn(chain, ToKdl(model.gravity)),
        q(model.nq),
        qd(model.nq),
        qdd(model.nq),
        tau(model.nq),
        tau_base(model.nq),
        wrenches(chain.getNrOfSegments(), KDL::Wrench::Zero()),
        jacobian(model.nq),
        mass(model.nq) {}

  KDL::Chain chain;        // the arm with its mounted payloads
  KDL::Chain probe_chain;  // massless links, for the regressor's probes
  KDL::ChainIdSolver_RNE id;
  KDL::ChainIdSolver_RNE probe_id;
  KDL::ChainFkSolverPos_recursive fk;
  KDL::ChainJntToJacSolver jac;
  KDL::ChainDynParam dyn;
  KDL::JntArray q, qd, qdd, tau, tau_base;
  KDL::Wrenches wrenches;
  KDL::Jacobian jacobian;
  KDL::JntSpaceInertiaMatrix mass;
  KDL::Frame frame;
};

DynamicsData::DynamicsData(const ArmModel& model)
    : nq_(model.nq), impl_(std::make_unique<Impl>(model)) {}

DynamicsData::~DynamicsData() = default;

void SetPayloads(const ArmModel& model, DynamicsData* data, const std::vector<Payload>& payloads) {
  ADB_CHECK_SIZE(data->nq(), model.nq);
  for (const Payload& p : payloads) {
    ADB_THROW_UNLESS_MSG(p.link >= 0 && p.link < model.nq, "payload link index out of range");
  }
  data->payloads_ = payloads;
  // each segment carries its link's inertia plus whatever payloads sit on it
  for (int i = 0; i < model.nq; ++i) {
    const SpatialInertia total = CombineInertia(model.links[i].inertia, PayloadOnLink(payloads, i));
    data->impl_->chain.segments[i].setInertia(ToKdl(total));
  }
}

namespace {

void Load(const Eigen::Ref<const Eigen::VectorXd>& v, KDL::JntArray* out) {
  ADB_CHECK_SIZE(v.size(), out->rows());
  out->data = v;
}

}  // namespace

void RigidBodyInverseDynamics(const ArmModel& model, DynamicsData* data,
                              const Eigen::Ref<const Eigen::VectorXd>& q,
                              const Eigen::Ref<const Eigen::VectorXd>& qd,
                              const Eigen::Ref<const Eigen::VectorXd>& qdd,
                              Eigen::Ref<Eigen::VectorXd> tau) {
  ADB_CHECK_SIZE(tau.size(), model.nq);
  DynamicsData::Impl& d = data->impl();
  Load(q, &d.q);
  Load(qd, &d.qd);
  Load(qdd, &d.qdd);
  const int rc = d.id.CartToJnt(d.q, d.qd, d.qdd, d.wrenches, d.tau);
  ADB_THROW_UNLESS_MSG(rc >= 0, "KDL inverse dynamics failed");
  tau = d.tau.data;
}

void InverseDynamics(const ArmModel& model, DynamicsData* data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd,
                     const Eigen::Ref<const Eigen::VectorXd>& qdd,
                     Eigen::Ref<Eigen::VectorXd> tau) {
  RigidBodyInverseDynamics(model, data, q, qd, qdd, tau);
  for (int i = 0; i < model.nq; ++i) {
    const JointModel& j = model.joints[i];
    tau[i] += j.damping * qd[i] + j.friction * std::tanh(qd[i] / model.coulomb_velocity_scale);
  }
}

Isometry3d EndEffectorPose(const ArmModel& model, DynamicsData* data,
                           const Eigen::Ref<const Eigen::VectorXd>& q) {
  DynamicsData::Impl& d = data->impl();
  Load(q, &d.q);
  d.fk.JntToCart(d.q, d.frame, model.nq + 1);
  return FromKdl(d.frame);
}

void LinkPoses(const ArmModel& model, DynamicsData* data,
               const Eigen::Ref<const Eigen::VectorXd>& q, std::vector<Isometry3d>* X_WL) {
  DynamicsData::Impl& d = data->impl();
  Load(q, &d.q);
  X_WL->resize(model.nq);
  for (int i = 0; i < model.nq; ++i) {
    d.fk.JntToCart(d.q, d.frame, i + 1);
    (*X_WL)[i] = FromKdl(d.frame);
  }
}

void EndEffectorJacobian(const ArmModel& model, DynamicsData* data,
                         const Eigen::Ref<const Eigen::VectorXd>& q, Matrix6xUpTo7d* J) {
  DynamicsData::Impl& d = data->impl();
  Load(q, &d.q);
  d.jac.JntToJac(d.q, d.jacobian);
  *J = d.jacobian.data;
  ADB_ASSERT(J->cols() == model.nq);
  (void)model;
}

void MassMatrix(const ArmModel& model, DynamicsData* data,
                const Eigen::Ref<const Eigen::VectorXd>& q, MatrixUpTo7d* M) {
  DynamicsData::Impl& d = data->impl();
  Load(q, &d.q);
  d.dyn.JntToMass(d.q, d.mass);
  *M = d.mass.data;
  ADB_ASSERT(M->rows() == model.nq);
  (void)model;
}

Energy ComputeEnergy(const ArmModel& model, DynamicsData* data,
                     const Eigen::Ref<const Eigen::VectorXd>& q,
                     const Eigen::Ref<const Eigen::VectorXd>& qd) {
  DynamicsData::Impl& d = data->impl();
  MatrixUpTo7d M;
  MassMatrix(model, data, q, &M);
  Energy e;
  e.kinetic = 0.5 * qd.dot(M * qd);
  for (int i = 0; i < model.nq; ++i) {
    d.fk.JntToCart(d.q, d.frame, i + 1);
    const KDL::RigidBodyInertia& I = d.chain.segments[i].getInertia();
    const KDL::Vector p_com = d.frame * I.getCOG();
    e.potential -= I.getMass() * KDL::dot(ToKdl(model.gravity), p_com);
  }
  return e;
}

void LinkRegressor(const ArmModel& model, DynamicsData* data, int link,
                   const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qd,
                   const Eigen::Ref<const Eigen::VectorXd>& qdd, MatrixUpTo7x10d* Y) {
  ADB_THROW_UNLESS(link >= 0 && link < model.nq);
  DynamicsData::Impl& d = data->impl();
  Load(q, &d.q);
  Load(qd, &d.qd);
  Load(qdd, &d.qdd);
  Y->resize(model.nq, 10);
  // dynamics is linear in pi: each column is the difference of two probes on a massless arm
  Vector10d base;
  base << 1, 0, 0, 0, 1, 0, 0, 1, 0, 1;
  KDL::Segment& seg = d.probe_chain.segments[link];
  seg.setInertia(FromParameters(base));
  d.probe_id.CartToJnt(d.q, d.qd, d.qdd, d.wrenches, d.tau_base);
  for (int k = 0; k < 10; ++k) {
    Vector10d probe = base;
    probe[k] += 1.0;
    seg.setInertia(FromParameters(probe));
    d.probe_id.CartToJnt(d.q, d.qd, d.qdd, d.wrenches, d.tau);
    Y->col(k) = d.tau.data - d.tau_base.data;
  }
  seg.setInertia(KDL::RigidBodyInertia::Zero());
}

}  // namespace adb::sim
