#pragma once

// Two toy methods that estimate continuous quantities, written against the Method interface
// alone: "exact_load" reads the true payloads (SetTruePayloads) and reports the payload mass
// and the ten inertial parameters of the last link with its load exactly; "constant_load"
// reports a constant mass (parameter "mass"). Both control with plain PD and have no torque
// model. Register them with RegisterToyEstimators.

#include <memory>
#include <string>
#include <vector>

#include "harness/method.h"
#include "sim/payload.h"

namespace adb::harness::test {

// plain PD on the measured state, feed-forward zero
inline void ToyPd(const MethodContext& ctx, const ControlInput& in, ControlOutput* out) {
  out->tau_ff.setZero(in.q.size());
  out->tau_fb = in.gain_scale *
                (ctx.kp.cwiseProduct(in.q_des - in.q) + ctx.kd.cwiseProduct(in.qd_des - in.qd));
}

/// Estimates the load exactly from the privileged true payloads.
class ExactLoadEstimator : public Method {
 public:
  explicit ExactLoadEstimator(const MethodContext& ctx)
      : ctx_(ctx), link_(ctx.arm->nq - 1), values_(Eigen::VectorXd::Zero(1 + kNumInertialParams)) {
    SetTruePayloads({});
  }

  void Control(const ControlInput& in, ControlOutput* out) override { ToyPd(ctx_, in, out); }
  bool Observe(const Sample&, bool, Eigen::Ref<Eigen::VectorXd>) override { return false; }

  // the estimate is the truth, computed when the payloads change
  void SetTruePayloads(const std::vector<sim::Payload>& payloads) override {
    double m = 0.0;
    for (const sim::Payload& p : payloads) m += p.inertia.mass;
    values_[0] = m;
    values_.tail<kNumInertialParams>() = sim::LinkInertialParameters(*ctx_.arm, payloads, link_);
  }

  std::vector<EstimatedQuantity> EstimatedQuantities() const override {
    std::vector<EstimatedQuantity> q = {MassQuantity()};
    for (const EstimatedQuantity& p : LoadParamQuantities(ctx_.arm->links[link_].name)) {
      q.push_back(p);
    }
    return q;
  }
  void ReadEstimates(Eigen::Ref<Eigen::VectorXd> values) const override { values = values_; }

 private:
  MethodContext ctx_;
  int link_;
  Eigen::VectorXd values_;  // mass, then pi of the last link (11)
};

/// Reports a constant payload mass whatever happens, and a weight vector of its own (no
/// truth) that counts the observed samples.
class ConstantLoadEstimator : public Method {
 public:
  explicit ConstantLoadEstimator(const MethodContext& ctx)
      : ctx_(ctx), mass_(ctx.params.value("mass", 1.0)) {}

  void Control(const ControlInput& in, ControlOutput* out) override { ToyPd(ctx_, in, out); }
  bool Observe(const Sample&, bool, Eigen::Ref<Eigen::VectorXd>) override {
    ++observed_;
    return false;
  }

  std::vector<EstimatedQuantity> EstimatedQuantities() const override {
    return {MassQuantity(), VectorQuantity("weights", 2)};
  }
  void ReadEstimates(Eigen::Ref<Eigen::VectorXd> values) const override {
    values[0] = mass_;
    values[1] = static_cast<double>(observed_);
    values[2] = -static_cast<double>(observed_);
  }

 private:
  MethodContext ctx_;
  double mass_;
  long observed_ = 0;
};

/// Registers "exact_load" and "constant_load" (parameter "mass" [kg], default 1).
inline void RegisterToyEstimators(MethodRegistry* registry) {
  MethodInfo exact;
  exact.name = "exact_load";
  exact.description = "reports the true load (test only)";
  exact.make = [](const MethodContext& ctx) -> std::unique_ptr<Method> {
    return std::make_unique<ExactLoadEstimator>(ctx);
  };
  registry->Register(exact);
  MethodInfo constant;
  constant.name = "constant_load";
  constant.description = "reports a constant mass (test only)";
  ParamSpec mass;
  mass.name = "mass";
  mass.default_value = 1.0;
  mass.description = "the reported mass [kg]";
  constant.params.push_back(mass);
  constant.make = [](const MethodContext& ctx) -> std::unique_ptr<Method> {
    return std::make_unique<ConstantLoadEstimator>(ctx);
  };
  registry->Register(constant);
}

}  // namespace adb::harness::test
