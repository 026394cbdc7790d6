// `oracle`: composite control with the simulated robot's true inverse dynamics and its current
// payload (privileged information, a lower bound for every learning method).

#include "methods/builtin.h"
#include "methods/feedback.h"
#include "sim/dynamics.h"

namespace adb::methods {
namespace {

using nlohmann::json;

// the method's parameters, read once from the validated JSON
struct OracleParams {
  bool gain_schedule = true;  // lower the PD gains over the episode like the learners do
  ControlLaw controller = ControlLaw::kComposite;

  static OracleParams Parse(const json& params) {
    OracleParams p;
    p.gain_schedule = params.at("gain_schedule").get<bool>();
    p.controller = ControlLawNames().Parse(params.at("controller"));
    return p;
  }
};

class OracleMethod final : public harness::Method {
 public:
  OracleMethod(const harness::MethodContext& ctx, const OracleParams& params)
      : arm_(*ctx.arm),
        dyn_(arm_),
        kp_(ctx.kp),
        kd_(ctx.kd),
        use_schedule_(params.gain_schedule),
        law_(params.controller),
        w_(ctx.natural_frequency),
        zeta_(ctx.damping_ratio) {}

  void SetTruePayloads(const std::vector<sim::Payload>& payloads) override {
    sim::SetPayloads(arm_, &dyn_, payloads);
  }

  // the true model from the first step on; the gain schedule applies if asked
  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    const double scale = use_schedule_ ? in.gain_scale : 1.0;
    out->tau_ff.resize(arm_.nq);
    if (law_ == ControlLaw::kComposite) {
      sim::InverseDynamics(arm_, &dyn_, in.q_des, in.qd_des, in.qdd_des, out->tau_ff);
      PdFeedback(kp_, kd_, scale, in, &out->tau_fb);
      return;
    }
    // computed torque: the feedback share is what the error terms add to the model torque
    ReferenceAcceleration(w_, zeta_, scale, in, &qdd_ref_);
    out->tau_fb.resize(arm_.nq);
    sim::InverseDynamics(arm_, &dyn_, in.q, in.qd, in.qdd_des, out->tau_ff);
    sim::InverseDynamics(arm_, &dyn_, in.q, in.qd, qdd_ref_, out->tau_fb);
    out->tau_fb -= out->tau_ff;
  }

  // the true dynamics: no data, no learned model
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c;
    harness::Privilege(&c, "true dynamics and payloads");
    return c;
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    if (train) return false;
    sim::InverseDynamics(arm_, &dyn_, s.q, s.qd, s.qdd, predicted);
    return true;
  }

 private:
  const sim::ArmModel& arm_;
  sim::DynamicsData dyn_;
  VectorUpTo7d kp_, kd_;
  bool use_schedule_;
  ControlLaw law_;
  double w_, zeta_;
  VectorUpTo7d qdd_ref_;
};

}  // namespace

harness::MethodInfo OracleMethodInfo() {
  harness::MethodInfo info;
  info.name = "oracle";
  info.description =
      "composite control with the true inverse dynamics and current payload (lower bound)";
  info.params = {harness::Bool("gain_schedule", true,
                               "lower the PD gains over the episode like the learners do"),
                 harness::OneOf("controller", ControlLaw::kComposite, ControlLawNames(),
                                "composite or computed_torque")};
  info.make = [](const harness::MethodContext& ctx) {
    return std::make_unique<OracleMethod>(ctx, OracleParams::Parse(ctx.params));
  };
  return info;
}

}  // namespace adb::methods
