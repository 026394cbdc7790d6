// `pd`: low-gain PD control alone, with the robot's nominal gains throughout (no schedule).

#include "methods/builtin.h"
#include "methods/feedback.h"

namespace adb::methods {
namespace {

class PdMethod final : public harness::Method {
 public:
  explicit PdMethod(const harness::MethodContext& ctx) : kp_(ctx.kp), kd_(ctx.kd) {}

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    out->tau_ff.setZero(kp_.size());
    PdFeedback(kp_, kd_, 1.0, in, &out->tau_fb);
  }

  bool Observe(const harness::Sample&, bool, Eigen::Ref<Eigen::VectorXd>) override { return false; }

  // no data, no model: feedback alone
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c;
    c.feedback_only = true;
    return c;
  }

 private:
  VectorUpTo7d kp_, kd_;
};

}  // namespace

harness::MethodInfo PdMethodInfo() {
  harness::MethodInfo info;
  info.name = "pd";
  info.description = "low-gain PD control only (paper 002's baseline)";
  info.make = [](const harness::MethodContext& ctx) { return std::make_unique<PdMethod>(ctx); };
  return info;
}

}  // namespace adb::methods
