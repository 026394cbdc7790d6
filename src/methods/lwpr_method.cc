// `lwpr`: one LWPR model of the inverse dynamics (q, qd, qdd) -> tau learned online from the
// measured samples, used in composite control tau = g(q_des, qd_des, qdd_des) + PD
// (papers 000 §II, 001 §III). Inputs are normalised by their spread along the trajectory,
// outputs by the nominal torque spread.

#include <utility>

#include "learn/lwpr.h"
#include "methods/builtin.h"
#include "methods/feedback.h"
#include "methods/lwpr_id.h"

namespace adb::methods {

using nlohmann::json;

// adaptbench's defaults for inverse dynamics over normalised inputs; anything in the
// method's "lwpr" parameter overrides them. Distance-metric adaptation is off by default: under
// sensor noise it shrinks the fields until the 21-input model of the 7-DOF arm runs into
// max_fields (measured on assets/sweeps/default.json), while fixed fields of width init_D keep
// nMSE at the same level with a tenth of the fields.
json LwprIdDefaults() {
  return json{{"init_D", 0.5},           {"init_alpha", 50.0},   {"w_gen", 0.2},
              {"w_prune", 0.95},         {"diag_only", true},    {"update_D", false},
              {"meta", false},           {"penalty", 1e-6},      {"init_lambda", 0.999},
              {"final_lambda", 0.99999}, {"tau_lambda", 0.9999}, {"nonfinite", "skip"}};
}

learn::LwprConfig MakeLwprIdConfig(const harness::MethodContext& ctx, const json& overrides) {
  const int n = ctx.arm->nq;
  json j = LwprIdDefaults();
  for (const auto& [k, v] : overrides.items()) j[k] = v;
  if (!j.contains("norm_in"))
    j["norm_in"] = std::vector<double>(ctx.state_scale.data(), ctx.state_scale.data() + 3 * n);
  if (!j.contains("norm_out"))
    j["norm_out"] = std::vector<double>(ctx.torque_scale.data(), ctx.torque_scale.data() + n);
  return learn::ParseLwprConfig(j, 3 * n, n, "", "method.params.lwpr");
}

// the learner configuration is checked once for a 3-joint and a 7-joint arm; a vector-valued
// entry must fit the robot it runs on
std::string CheckLwprIdOverrides(const json& overrides) {
  json j = LwprIdDefaults();
  for (const auto& [k, v] : overrides.items()) j[k] = v;
  std::string first_error;
  for (const int n : {3, 7}) {
    try {
      learn::ParseLwprConfig(j, 3 * n, n, "", "lwpr");
      return "";
    } catch (const std::exception& e) {
      if (first_error.empty()) first_error = e.what();
    }
  }
  return first_error;
}

long LwprStateSize(const learn::LwprModel& model) {
  long n = 0;
  const long n_in = model.n_in();
  const long metric = model.config.diag_only ? n_in : n_in * n_in;
  for (const learn::LwprSubModel& sub : model.sub) {
    for (const learn::LwprField& rf : sub.rfs) {
      // n_reg, beta0, sum_e2, SSp and the trust flag; the packed statistics; centre; metric
      n += 5 + static_cast<long>(rf.data.size()) + n_in + metric;
    }
  }
  return n;
}

namespace {

// the method's parameters, read once from the validated JSON
struct LwprParams {
  json lwpr = json::object();  // overrides of the inverse-dynamics defaults (LwprIdDefaults)

  static LwprParams Parse(const json& params) { return {params.at("lwpr")}; }
};

class LwprMethod final : public harness::Method {
 public:
  // `config`: the learner configuration for the cell's robot (MakeLwprIdConfig)
  LwprMethod(const harness::MethodContext& ctx, learn::LwprConfig config)
      : n_(ctx.arm->nq),
        config_(std::move(config)),
        model_(config_),
        ws_(model_),
        kp_(ctx.kp),
        kd_(ctx.kd),
        x_(3 * n_),
        y_(n_) {}

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    out->tau_ff.setZero(n_);
    if (in.feedforward_enabled) {
      x_ << in.q_des, in.qd_des, in.qdd_des;
      learn::Predict(model_, &ws_, x_, y_);
      if (y_.allFinite()) {
        out->tau_ff = y_;
      } else {
        ++warnings_;
      }
    }
    PdFeedback(kp_, kd_, in.gain_scale, in, &out->tau_fb);
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    x_ << s.q, s.qd, s.qdd;
    if (train) {
      y_ = s.tau;
      learn::Update(config_, &model_, &ws_, x_, y_);
      return false;
    }
    learn::Predict(model_, &ws_, x_, predicted);
    return true;
  }

  harness::MethodCosts Costs() const override {
    harness::MethodCosts c;
    c.online = true;
    c.models = 1;
    c.parameters = LwprStateSize(model_);
    return c;
  }

  // non-finite predictions, and non-finite samples the learner skipped
  int warnings() const override { return warnings_ + static_cast<int>(model_.n_rejected); }

  json Diagnostics() const override {
    json fields = json::array(), capped = json::array(), pruned = json::array();
    for (int o = 0; o < n_; ++o) {
      fields.push_back(model_.n_rf(o));
      capped.push_back(model_.sub[static_cast<std::size_t>(o)].n_capped);
      pruned.push_back(model_.sub[static_cast<std::size_t>(o)].n_pruned);
    }
    return json{
        {"fields", fields}, {"capped", capped}, {"pruned", pruned}, {"updates", model_.n_data}};
  }

 private:
  int n_;
  learn::LwprConfig config_;
  learn::LwprModel model_;
  learn::LwprWorkspace ws_;
  VectorUpTo7d kp_, kd_;
  Eigen::VectorXd x_, y_;
  int warnings_ = 0;
};

}  // namespace

harness::MethodInfo LwprMethodInfo() {
  harness::MethodInfo info;
  info.name = "lwpr";
  info.description = "one LWPR inverse-dynamics model learned online, composite control";
  info.params = {harness::JsonObject("lwpr",
                                     "LWPR configuration overriding adaptbench's inverse-dynamics "
                                     "defaults (init_D 0.5 over normalised inputs, w_gen 0.2, "
                                     "diagonal D kept fixed)")};
  info.check_all = [](const json& params) {
    return CheckLwprIdOverrides(LwprParams::Parse(params).lwpr);
  };
  info.make = [](const harness::MethodContext& ctx) {
    const LwprParams params = LwprParams::Parse(ctx.params);
    return std::make_unique<LwprMethod>(ctx, MakeLwprIdConfig(ctx, params.lwpr));
  };
  return info;
}

}  // namespace adb::methods
