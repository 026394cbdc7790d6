// `oracle`: composite control with the simulated robot's true inverse dynamics and its current
// payload (privileged information, a lower bound for every learning method).

#include "methods/builtin.h"
#include "methods/feedback.h"
#include "sim/dynamics.h"

namespace adb::methods {
namespace {

class OracleMethod final : public harness::Method {
 public:
  explicit OracleMethod(const harness::MethodContext& ctx)
      : arm_(*ctx.arm), dyn_(arm_), kp_(ctx.kp), kd_(ctx.kd),
        use_schedule_(ctx.params.at("gain_schedule").get<bool>()) {}

  void SetTruePayloads(const std::vector<sim::Payload>& payloads) override {
    sim::SetPayloads(arm_, &dyn_, payloads);
  }

  // the true model from the first step on; the gain schedule applies if asked
  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    out->tau_ff.resize(arm_.nq);
    sim::InverseDynamics(arm_, &dyn_, in.q_des, in.qd_des, in.qdd_des, out->tau_ff);
    PdFeedback(kp_, kd_, use_schedule_ ? in.gain_scale : 1.0, in, &out->tau_fb);
  }

  bool Observe(const harness::Sample& s, bool train, Eigen::Ref<Eigen::VectorXd> predicted) override {
    if (train) return false;
    sim::InverseDynamics(arm_, &dyn_, s.q, s.qd, s.qdd, predicted);
    return true;
  }

 private:
  const sim::ArmModel& arm_;
  sim::DynamicsData dyn_;
  VectorUpTo7d kp_, kd_;
  bool use_schedule_;
};

}  // namespace

harness::MethodInfo OracleMethodInfo() {
  harness::MethodInfo info;
  info.name = "oracle";
  info.description = "composite control with the true inverse dynamics and current payload (lower bound)";
  info.params = {{"gain_schedule", true, "lower the PD gains over the episode like the learners do", {}}};
  info.make = [](const harness::MethodContext& ctx) { return std::make_unique<OracleMethod>(ctx); };
  return info;
}

}  // namespace adb::methods
