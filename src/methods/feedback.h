#pragma once

/// @file
/// The PD feedback law shared by the controllers: tau_fb = s (Kp (q_des - q) + Kd (qd_des - qd)).

#include "harness/method.h"

namespace adb::methods {

/// Writes the scaled PD feedback of `in` into `tau_fb` (nq).
inline void PdFeedback(const VectorUpTo7d& kp, const VectorUpTo7d& kd, double scale,
                       const harness::ControlInput& in, VectorUpTo7d* tau_fb) {
  tau_fb->noalias() =
      scale * (kp.cwiseProduct(in.q_des - in.q) + kd.cwiseProduct(in.qd_des - in.qd));
}

/// Zeroes a feed-forward torque that is not finite (a model outside its data): returns 1 when it
/// did, for the method's warning count, else 0.
inline int ZeroIfNonFinite(VectorUpTo7d* tau_ff) {
  if (tau_ff->allFinite()) return 0;
  tau_ff->setZero();
  return 1;
}

/// The reference acceleration of computed-torque control (paper 002, eq. 2):
/// qdd_ref = qdd_des + s (w^2 (q_des - q) + 2 zeta w (qd_des - qd)).
inline void ReferenceAcceleration(double w, double zeta, double scale,
                                  const harness::ControlInput& in, VectorUpTo7d* qdd_ref) {
  qdd_ref->noalias() =
      in.qdd_des + scale * (w * w * (in.q_des - in.q) + 2.0 * zeta * w * (in.qd_des - in.qd));
}

/// The control law a model-based method uses.
enum class ControlLaw {
  kComposite,       // tau = f(q_des, qd_des, qdd_des) + PD           (papers 000/001)
  kComputedTorque,  // tau = f(q, qd, qdd_ref)                         (paper 002)
};

/// The names of the control laws in the `controller` parameter.
inline const harness::EnumNames<ControlLaw>& ControlLawNames() {
  static const harness::EnumNames<ControlLaw> names{
      {"composite", ControlLaw::kComposite}, {"computed_torque", ControlLaw::kComputedTorque}};
  return names;
}

}  // namespace adb::methods
