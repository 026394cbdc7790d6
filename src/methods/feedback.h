#pragma once

/// @file
/// The PD feedback law shared by the controllers: tau_fb = s (Kp (q_des - q) + Kd (qd_des - qd)).

#include "harness/method.h"

namespace adb::methods {

/// Writes the scaled PD feedback of `in` into `tau_fb` (nq).
inline void PdFeedback(const VectorUpTo7d& kp, const VectorUpTo7d& kd, double scale,
                       const harness::ControlInput& in, VectorUpTo7d* tau_fb) {
  tau_fb->noalias() = scale * (kp.cwiseProduct(in.q_des - in.q) + kd.cwiseProduct(in.qd_des - in.qd));
}

}  // namespace adb::methods
