// `augmented` (paper 000 §IV): one inverse model whose context c is continuous, the payload's
// mass, built from learned models at two or more labeled masses of one payload shape. The
// dynamics are linear in the load's inertial parameters, and a shape of varying mass spans a
// line of them, so tau = A(x) + B(x) c with B = (g2 - g1) / (m2 - m1), A = g1 - B m1 for two
// models (least squares over more: the reference regressor of paper 001 with the mass as its
// one parameter). The mass is tracked by a Kalman filter under a random walk, the observation
// noise from the LWPR confidence bounds of the models the augmented model is made of (000
// Table II), or estimated per step from the prior alone (`temporal: none`); offline, the RTS
// smoother. Control either leaves the estimate out (pure feedback) or uses it in the
// feed-forward tau = A(x_des) + B(x_des) c^ + PD. With `context: true` the model's predictions
// and feed-forward take the payload's true mass instead of the estimate (privileged, like the
// oracle: the augmented model's accuracy alone, on labeled and unlabeled masses).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

#include "estimate/kalman.h"
#include "estimate/reference_regressor.h"
#include "harness/load_schedule.h"
#include "methods/builtin.h"
#include "methods/feedback.h"
#include "methods/multi_model_params.h"
#include "methods/reference_models.h"

namespace adb::methods {
namespace {

using nlohmann::json;

enum class Temporal { kKalman, kNone };
const harness::EnumNames<Temporal>& TemporalNames() {
  static const harness::EnumNames<Temporal> names{{"kalman", Temporal::kKalman},
                                                  {"none", Temporal::kNone}};
  return names;
}

enum class ContextSource { kEstimated, kTrue };
const harness::EnumNames<ContextSource>& ContextSourceNames() {
  static const harness::EnumNames<ContextSource> names{{"estimated", ContextSource::kEstimated},
                                                       {"true", ContextSource::kTrue}};
  return names;
}

// how the filter parameterises the mass: c itself, or u = log c (every estimate positive)
enum class MassParam { kLinear, kLog };
const harness::EnumNames<MassParam>& MassParamNames() {
  static const harness::EnumNames<MassParam> names{{"linear", MassParam::kLinear},
                                                   {"log", MassParam::kLog}};
  return names;
}

enum class ControlMode { kFeedback, kAugmented };
const harness::EnumNames<ControlMode>& ControlNames() {
  static const harness::EnumNames<ControlMode> names{{"feedback", ControlMode::kFeedback},
                                                     {"augmented", ControlMode::kAugmented}};
  return names;
}

struct AugmentedParams {
  std::vector<json> contexts;  // canonical payloads at known masses, one shape
  ReferenceModelSettings models;
  Temporal temporal = Temporal::kKalman;
  double transition_std = 0.003;      // random walk per step [kg]
  double prior_std = 1.0;             // about the labeled masses' midpoint [kg]
  double min_observation_std = 0.01;  // [N m]
  ControlMode control = ControlMode::kAugmented;
  ContextSource context = ContextSource::kEstimated;
  MassParam mass = MassParam::kLinear;

  static std::vector<harness::ParamSpec> Specs() {
    // optional, so that no existing cell's id changes
    harness::ParamSpec mass = harness::OneOf(
        "mass", MassParam::kLinear, MassParamNames(),
        "what the filter estimates: the mass (linear), or its logarithm (log: an extended Kalman "
        "filter, every estimate a positive mass; transition_std and prior_std are then relative, "
        "the same in kilograms at the labeled masses' midpoint)");
    mass.optional = true;
    return {mass,
            harness::PayloadList("contexts", {"sphere_0.75kg", "sphere_2.25kg"}, 2,
                                 "labeled contexts: one payload shape at two or more masses"),
            harness::IntAtLeast("training_iterations", 0, 0,
                                "trajectory periods of training per labeled context; 0: the "
                                "episode's training_iterations"),
            harness::Bool("online_training", true,
                          "each context's model learns online in its phase, composite control "
                          "after training_pd_iterations periods of PD; false: PD throughout"),
            harness::IntAtLeast("training_pd_iterations", 3, 0,
                                "periods of pure PD at the start of each online phase"),
            harness::OneOf("models", ContextModels::kLwpr, ContextModelsNames(),
                           "the labeled models: learned (lwpr) or the arm's true dynamics (true)"),
            harness::JsonObject("lwpr", "LWPR configuration overrides"),
            harness::OneOf("temporal", Temporal::kKalman, TemporalNames(),
                           "Kalman filtering under a random walk, or each step's evidence with "
                           "the prior alone"),
            harness::NumberInRange("transition_std", 0.003,
                                   {0.0, std::numeric_limits<double>::max(), false, false},
                                   "standard deviation of the mass's random walk per step [kg]"),
            harness::PositiveNumber("prior_std", 1.0,
                                    "prior standard deviation of the mass about the labeled "
                                    "masses' midpoint [kg]"),
            harness::PositiveNumber("min_observation_std", 0.01,
                                    "floor of the observation noise per joint [N m]"),
            harness::OneOf("control", ControlMode::kAugmented, ControlNames(),
                           "feedback: estimate only, pure PD; augmented: tau = A + B c^ + PD"),
            harness::OneOf("context", ContextSource::kEstimated, ContextSourceNames(),
                           "the mass the model predicts and feeds forward with: the estimate, or "
                           "the payload's true mass (privileged: the model's accuracy alone)")};
  }

  static AugmentedParams Parse(const json& p) {
    AugmentedParams a;
    for (const json& c : p.at("contexts")) a.contexts.push_back(c);
    a.models.true_models = ContextModelsNames().Parse(p.at("models")) == ContextModels::kTrue;
    a.models.lwpr = p.at("lwpr");
    a.models.training_iterations = p.at("training_iterations").get<int>();
    a.models.online = p.at("online_training").get<bool>();
    a.models.pd_iterations = p.at("training_pd_iterations").get<int>();
    a.temporal = TemporalNames().Parse(p.at("temporal"));
    a.transition_std = p.at("transition_std").get<double>();
    a.prior_std = p.at("prior_std").get<double>();
    a.min_observation_std = p.at("min_observation_std").get<double>();
    a.control = ControlNames().Parse(p.at("control"));
    a.context = ContextSourceNames().Parse(p.at("context"));
    a.mass = MassParamNames().Parse(p.value("mass", json("linear")));
    return a;
  }
};

std::string Show(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

class AugmentedMethod final : public harness::Method {
 public:
  AugmentedMethod(const harness::MethodContext& ctx, const AugmentedParams& params)
      : n_(ctx.arm->nq),
        temporal_(params.temporal),
        control_(params.control),
        true_context_(params.context == ContextSource::kTrue),
        min_r_(params.min_observation_std * params.min_observation_std),
        kp_(ctx.kp),
        kd_(ctx.kd),
        x_(3 * n_) {
    // the labeled contexts: one payload each, on one link, of one shape (com and inertia per
    // kilogram), at different masses
    std::vector<std::vector<sim::Payload>> loads;
    std::vector<std::string> names;
    Eigen::MatrixXd masses(1, static_cast<Eigen::Index>(params.contexts.size()));
    for (std::size_t i = 0; i < params.contexts.size(); ++i) {
      const std::vector<sim::Payload> p =
          harness::AttachCanonicalPayload(*ctx.arm, params.contexts[i]);
      const sim::Payload& a = p.at(0);
      const std::string where = "contexts[" + std::to_string(i) + "]";
      if (!(a.inertia.mass > 0.0)) {
        throw std::invalid_argument(where + ": '" + a.name + "' has no mass");
      }
      if (i > 0) {
        const sim::Payload& b = loads[0][0];
        const bool same_shape =
            a.link == b.link && (a.inertia.com - b.inertia.com).norm() <= 1e-9 &&
            (a.inertia.inertia / a.inertia.mass - b.inertia.inertia / b.inertia.mass)
                    .cwiseAbs()
                    .maxCoeff() <= 1e-9;
        if (!same_shape) {
          throw std::invalid_argument(
              where + ": '" + a.name + "' is not the shape of contexts[0] '" + b.name +
              "' (a continuous context varies the mass of one payload: the same link, centre of "
              "mass and inertia per kilogram)");
        }
        for (std::size_t j = 0; j < i; ++j) {
          if (std::abs(loads[j][0].inertia.mass - a.inertia.mass) <= 1e-9) {
            throw std::invalid_argument(where + ": '" + a.name + "' has the mass of contexts[" +
                                        std::to_string(j) + "] (" + Show(a.inertia.mass) +
                                        " kg): the labeled masses must differ");
          }
        }
      }
      masses(0, static_cast<Eigen::Index>(i)) = a.inertia.mass;
      link_ = a.link;
      loads.push_back(p);
      names.push_back(a.name);
    }
    ref_ = std::make_unique<estimate::ReferenceRegressor>(
        estimate::ReferenceRegressor::Labeled(masses));
    models_ = std::make_unique<ReferenceModels>(ctx, loads, names, params.models);
    // the filter: prior about the labeled masses' midpoint
    // (log: in units of the midpoint, u = log c)
    const double mid = 0.5 * (masses.minCoeff() + masses.maxCoeff());
    log_mass_ = params.mass == MassParam::kLog;
    const double unit = log_mass_ ? mid : 1.0;
    estimate::GaussianBelief prior;
    prior.mean = estimate::ParamVector::Constant(1, log_mass_ ? std::log(mid) : mid);
    prior.cov = estimate::ParamMatrix::Constant(1, 1, std::pow(params.prior_std / unit, 2));
    q_ = std::pow(params.transition_std / unit, 2);
    kf_ = std::make_unique<estimate::RandomWalkKalman>(prior, Eigen::MatrixXd::Constant(1, 1, q_));
    belief_ = prior;
    const int m = models_->size();
    G_.resize(n_, m);
    conf_.resize(n_, m);
    Y_.resize(n_, 2);
    w_.resize(m);
    r_.resize(n_);
    y_.resize(n_);
    a_.resize(n_);
    B_.resize(n_, 1);
    filtered_.reserve(static_cast<std::size_t>(std::max<long>(ctx.episode_steps, 0)));
    step_of_observation_.reserve(static_cast<std::size_t>(std::max<long>(ctx.episode_steps, 0)));
  }

  std::vector<harness::TrainingRequest> TrainingPhases() const override {
    return models_->TrainingPhases();
  }
  void Train(const std::vector<harness::TrainingSet>& sets) override { models_->Train(sets); }
  void ObserveTraining(int phase, const harness::Sample& s) override {
    models_->ObserveTraining(phase, s);
  }

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    out->tau_ff.setZero(n_);
    if (models_->PhaseFeedforward(in, &out->tau_ff)) {
      // a labeled phase: composite control with the model being learned
    } else if (in.feedforward_enabled && control_ == ControlMode::kAugmented) {
      x_ << in.q_des, in.qd_des, in.qdd_des;
      models_->Predict(x_, &G_);
      ref_->Apply(G_, Y_);
      out->tau_ff.noalias() = Y_.col(0) + Y_.col(1) * ContextValue();
      warnings_ += ZeroIfNonFinite(&out->tau_ff);
    }
    PdFeedback(kp_, kd_, in.gain_scale, in, &out->tau_fb);
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    x_ << s.q, s.qd, s.qdd;
    models_->Predict(x_, &G_, &conf_);
    ref_->Apply(G_, Y_);
    if (train) {
      // y = A + B c + eta, eta's variance from the models' bounds weighted as they enter the
      // augmented model at the current estimate: A + B c = sum_i w_i(c) g_i
      w_.noalias() = ref_->weights().col(0) + ref_->weights().col(1) * Mass(belief_.mean[0]);
      for (int j = 0; j < n_; ++j) {
        double v = 0.0;
        for (int i = 0; i < static_cast<int>(w_.size()); ++i) {
          v += w_[i] * w_[i] * conf_(j, i) * conf_(j, i);
        }
        r_[j] = std::max(v, min_r_);  // +inf (no field active) stays: the step is skipped
      }
      y_ = s.tau;
      a_ = Y_.col(0);
      B_ = Y_.col(1);
      if (log_mass_) {
        // linearised at u0: A + B e^u ~ (A + B e^u0 (1 - u0)) + B e^u0 u
        const double u0 = belief_.mean[0], c0 = std::exp(u0);
        a_ += B_ * (c0 * (1.0 - u0));
        B_ *= c0;
      }
      if (temporal_ == Temporal::kKalman) {
        kf_->Step(y_, a_, B_, r_);
        belief_ = kf_->belief();
      } else {
        kf_->StaticPosterior(y_, a_, B_, r_, &belief_);
      }
      if (temporal_ == Temporal::kKalman && filtered_.size() < filtered_.capacity()) {
        filtered_.push_back(kf_->belief());
      }
    }
    if (step_of_observation_.size() < step_of_observation_.capacity()) {
      step_of_observation_.push_back(static_cast<long>(filtered_.size()) - 1);
    }
    ++observed_;
    if (train) return false;
    predicted.noalias() = Y_.col(0) + Y_.col(1) * ContextValue();
    return true;
  }

  // privileged, read only with `context: true`: the mass on the labeled contexts' link
  void SetTruePayloads(const std::vector<sim::Payload>& payloads) override {
    true_mass_ = 0.0;
    for (const sim::Payload& p : payloads) {
      if (p.link == link_) true_mass_ += p.inertia.mass;
    }
  }

  std::vector<harness::EstimatedQuantity> EstimatedQuantities() const override {
    return {harness::MassQuantity()};
  }
  void ReadEstimates(Eigen::Ref<Eigen::VectorXd> values) const override {
    values[0] = Mass(belief_.mean[0]);
  }

  // the RTS smoother over the filtered beliefs, read per observed sample (when the whole
  // episode was recorded and the estimate is temporal)
  std::vector<harness::OfflineEstimate> OfflineEstimates() const override {
    if (temporal_ != Temporal::kKalman || filtered_.empty() ||
        static_cast<long>(step_of_observation_.size()) != observed_) {
      return {};
    }
    const std::vector<estimate::GaussianBelief> smoothed =
        estimate::SmoothRandomWalk(filtered_, Eigen::MatrixXd::Constant(1, 1, q_));
    harness::OfflineEstimate out;
    out.name = "smoothed";
    out.values.resize(observed_, 1);
    for (long k = 0; k < observed_; ++k) {
      const long t = step_of_observation_[static_cast<std::size_t>(k)];
      out.values(k, 0) =
          Mass(t >= 0 ? smoothed[static_cast<std::size_t>(t)].mean[0] : kf_->belief().mean[0]);
    }
    return {out};
  }

  int warnings() const override { return warnings_ + models_->rejected(); }

  // the labeled models' data and size, and the filter's mass estimate and variance; the true
  // mass (context: true) is privileged
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c = models_->Costs();
    c.online = true;
    if (true_context_) harness::Privilege(&c, "true payload mass");
    c.parameters += 2;
    return c;
  }

  json Diagnostics() const override {
    return json{{"contexts", models_->Diagnostics()},
                {"filter_steps", kf_->steps()},
                {"skipped_observations", kf_->skipped()}};
  }

 private:
  double ContextValue() const { return true_context_ ? true_mass_ : Mass(belief_.mean[0]); }
  // the mass of a filter state
  double Mass(double state) const { return log_mass_ ? std::exp(state) : state; }

  int n_;
  Temporal temporal_;
  ControlMode control_;
  bool true_context_;
  bool log_mass_ = false;
  int link_ = 0;
  double true_mass_ = 0.0;
  double min_r_, q_ = 0.0;
  VectorUpTo7d kp_, kd_;
  std::unique_ptr<estimate::ReferenceRegressor> ref_;
  std::unique_ptr<ReferenceModels> models_;
  std::unique_ptr<estimate::RandomWalkKalman> kf_;
  estimate::GaussianBelief belief_;
  Eigen::VectorXd x_;
  estimate::ModelOutputs G_, conf_;
  estimate::RegressorEstimate Y_;
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, estimate::kMaxReferenceModels, 1> w_;
  estimate::ObservationVector r_, y_, a_;
  estimate::ObservationMatrix B_;
  std::vector<estimate::GaussianBelief> filtered_;
  std::vector<long> step_of_observation_;
  long observed_ = 0;
  int warnings_ = 0;
};

std::string CheckAugmented(const json& params) {
  try {
    AugmentedParams::Parse(params);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return CheckReferenceModelLwpr(params);
}

}  // namespace

harness::MethodInfo AugmentedMethodInfo() {
  harness::MethodInfo info;
  info.name = "augmented";
  info.description =
      "paper 000 §IV: one augmented model tau = A + B c over a continuous context (the payload's "
      "mass) from LWPR models at two or more labeled masses of one shape; c tracked by a Kalman "
      "filter (or per step), optionally used in the feed-forward";
  info.params = AugmentedParams::Specs();
  info.check_all = CheckAugmented;
  info.make = [](const harness::MethodContext& ctx) {
    return std::make_unique<AugmentedMethod>(ctx, AugmentedParams::Parse(ctx.params));
  };
  return info;
}

}  // namespace adb::methods
