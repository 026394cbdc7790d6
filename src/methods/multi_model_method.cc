// `multi-model` and `em-separation` (paper 000 §III): one LWPR inverse model per discrete
// context; the context is inferred every step from how well each model predicts the measured
// torque, N(tau; g_i(q, qd, qdd), sigma_i^2) with the joints independent, with or without an HMM
// over the contexts; the most probable context picks the feed-forward model (or the posterior
// mixes them) and the model that trains on the sample. `multi-model` learns the models from
// labeled phases, one per context; `em-separation` separates unlabeled data recorded under the
// cell's switching schedule by hard-assignment EM first.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

#include "common/rng.h"
#include "estimate/hmm.h"
#include "learn/lwpr.h"
#include "methods/builtin.h"
#include "methods/feedback.h"
#include "methods/lwpr_id.h"
#include "methods/multi_model_params.h"
#include "sim/dynamics.h"

namespace adb::methods {
namespace {

using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNegInf = -kInf;

// K LWPR models with the context estimator; the online part of both methods
class MultiModelMethod : public harness::Method {
 public:
  MultiModelMethod(const harness::MethodContext& ctx, const MultiModelParams& params)
      : arm_(*ctx.arm),
        n_(ctx.arm->nq),
        k_(static_cast<int>(ctx.contexts.size())),
        ctx_names_(ctx.context_names),
        ctx_payloads_(ctx.contexts),
        training_iterations_(ctx.training_iterations),
        true_models_(params.models == ContextModels::kTrue),
        hmm_temporal_(params.temporal == TemporalModel::kHmm),
        variance_(params.variance),
        mixture_(params.feedforward == Feedforward::kMixture),
        train_online_(params.train_online),
        sigma_(params.sigma),
        config_(MakeLwprIdConfig(ctx, params.lwpr)),
        hmm_(MakeHmmChecked(k_, params.stay_probability)),
        belief_(hmm_),
        kp_(ctx.kp),
        kd_(ctx.kd),
        x_(3 * n_),
        y_(n_),
        yhat_(n_, k_),
        conf_(n_, k_),
        log_lik_(k_),
        log_post_(k_),
        posterior_(k_),
        sigma_floor_(1e-6 * ctx.torque_scale.array().max(1e-3).matrix()),
        pooled_sd_(n_),
        record_(k_, std::max<long>(ctx.episode_steps, 0)),
        period_steps_(ctx.period_steps),
        dt_(ctx.dt) {
    ResetModels();
    if (true_models_) {
      for (int i = 0; i < k_; ++i) {
        dyn_.push_back(std::make_unique<sim::DynamicsData>(arm_));
        sim::SetPayloads(arm_, dyn_.back().get(), ctx.contexts[i]);
      }
    }
    log_post_ = hmm_.log_prior;
    posterior_ = log_post_.array().exp();
  }

  // one labeled phase per context (none for the true models)
  std::vector<harness::TrainingRequest> TrainingPhases() const override {
    std::vector<harness::TrainingRequest> r;
    for (int c = 0; c < k_ && !true_models_; ++c) {
      r.push_back({ctx_names_[c], ctx_payloads_[c], c, training_iterations_});
    }
    return r;
  }

  // the labeled phases: each context's model learns its phase's samples
  void Train(const std::vector<harness::TrainingSet>& sets) override {
    ResetModels();
    for (const harness::TrainingSet& set : sets) {
      const int c = set.request.context;
      if (c < 0 || c >= k_) continue;
      for (const harness::Sample& s : set.samples) TrainModel(c, s);
    }
  }

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    out->tau_ff.setZero(n_);
    if (in.feedforward_enabled) {
      x_ << in.q_des, in.qd_des, in.qdd_des;
      if (mixture_) {
        for (int i = 0; i < k_; ++i) {
          if (posterior_[i] <= 0.0) continue;
          PredictModel(i, x_, y_);
          out->tau_ff += posterior_[i] * y_;
        }
      } else {
        PredictModel(context_, x_, y_);
        out->tau_ff = y_;
      }
      warnings_ += ZeroIfNonFinite(&out->tau_ff);
    }
    PdFeedback(kp_, kd_, in.gain_scale, in, &out->tau_fb);
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    x_ << s.q, s.qd, s.qdd;
    y_ = s.tau;
    LogLikelihoods(x_, y_);
    // the record for the offline estimates
    if (n_recorded_ < record_.cols()) record_.col(n_recorded_) = log_lik_;
    ++n_observed_;
    n_recorded_ = std::min<long>(n_observed_, record_.cols());
    // the online posterior
    if (hmm_temporal_) {
      estimate::FilterStep(hmm_, &belief_, log_lik_);
      log_post_ = belief_.log_posterior();
    } else {
      estimate::StaticPosterior(hmm_.log_prior, log_lik_, log_post_);
    }
    posterior_ = log_post_.array().exp();
    context_ = 0;
    for (int i = 1; i < k_; ++i) {
      if (log_post_[i] > log_post_[context_]) context_ = i;
    }
    if (train) {
      if (train_online_) {
        TrainModel(context_, s);
        ++trained_online_[context_];
      }
      return false;
    }
    // held out: the estimated context's prediction (or the mixture)
    if (mixture_) {
      predicted.setZero();
      for (int i = 0; i < k_; ++i) {
        if (posterior_[i] > 0.0) predicted += posterior_[i] * yhat_.col(i);
      }
    } else {
      predicted = yhat_.col(context_);
    }
    return true;
  }

  harness::Estimates CurrentEstimates() const override {
    harness::Estimates e;
    e.context = context_;
    e.posterior.assign(posterior_.data(), posterior_.data() + k_);
    return e;
  }
  int EstimatedContext() const override { return context_; }

  // smoothing and Viterbi over the recorded likelihoods (only when the whole episode fit)
  std::vector<harness::OfflineContextEstimate> OfflineContextEstimates() const override {
    if (n_observed_ == 0 || n_observed_ > record_.cols()) return {};
    const Eigen::MatrixXd lik = record_.leftCols(n_observed_);
    Eigen::MatrixXd post;
    estimate::Smooth(hmm_, lik, &post);
    return {{"smoothed", estimate::ColumnArgmax(post)}, {"viterbi", estimate::Viterbi(hmm_, lik)}};
  }

  // the training data of its phases, K models (none learned with the true models)
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c = harness::TrainingDataCosts(TrainingPhases(), period_steps_, dt_);
    c.online = train_online_ && !true_models_;
    if (true_models_) harness::Privilege(&c, "true dynamics per context");
    c.models = true_models_ ? 0 : k_;
    for (const learn::LwprModel& m : models_) c.parameters += LwprStateSize(m);
    return c;
  }

  int warnings() const override {
    int rejected = 0;
    for (const learn::LwprModel& m : models_) rejected += static_cast<int>(m.n_rejected);
    return warnings_ + rejected;
  }

  json Diagnostics() const override {
    json models = json::array();
    for (int i = 0; i < k_; ++i) {
      json fields = json::array();
      for (int o = 0; o < n_; ++o) fields.push_back(models_[i].n_rf(o));
      models.push_back({{"context", ctx_names_[i]},
                        {"fields", fields},
                        {"updates", models_[i].n_data},
                        {"trained_online", trained_online_[i]}});
    }
    return json{
        {"models", models}, {"uninformative_steps", belief_.skipped()}, {"observed", n_observed_}};
  }

 protected:
  static estimate::HmmModel MakeHmmChecked(int k, double stay) {
    if (k < 1) {
      throw std::invalid_argument(
          "K: the method needs a load schedule with discrete contexts (static, sudden or "
          "random_switch), got K = 0");
    }
    return estimate::MakeStayHmm(k, stay);
  }

  // fresh, empty models
  void ResetModels() {
    models_.clear();
    ws_.clear();
    for (int i = 0; i < k_; ++i) models_.emplace_back(config_);
    for (int i = 0; i < k_; ++i) ws_.emplace_back(models_[i]);
    trained_online_.assign(k_, 0);
  }

  // model i's torque at x = (q, qd, qdd)
  void PredictModel(int i, const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> y) {
    if (true_models_) {
      sim::InverseDynamics(arm_, dyn_[i].get(), x.segment(0, n_), x.segment(n_, n_),
                           x.segment(2 * n_, n_), y);
    } else {
      learn::Predict(models_[i], &ws_[i], x, y);
    }
  }

  void TrainModel(int c, const harness::Sample& s) {
    if (true_models_) return;
    x_ << s.q, s.qd, s.qdd;
    y_ = s.tau;
    learn::Update(config_, &models_[c], &ws_[c], x_, y_);
  }

  // log N(y; yhat_i, sigma_i^2) summed over the joints, per model, into log_lik_ (constants
  // dropped); yhat_ and conf_ keep every model's prediction
  void LogLikelihoods(const Eigen::Ref<const Eigen::VectorXd>& x,
                      const Eigen::Ref<const Eigen::VectorXd>& y) {
    for (int i = 0; i < k_; ++i) {
      if (true_models_) {
        PredictModel(i, x, yhat_.col(i));
      } else {
        learn::Predict(models_[i], &ws_[i], x, yhat_.col(i), conf_.col(i));
      }
    }
    if (variance_ == ObservationVariance::kLwprPooled) {
      // the bounds' root mean square over the models that cover x, per joint: the same
      // input-dependent noise level for every hypothesis
      for (int j = 0; j < n_; ++j) {
        double s2 = 0.0;
        int covered = 0;
        for (int m = 0; m < k_; ++m) {
          if (!std::isfinite(conf_(j, m))) continue;
          s2 += conf_(j, m) * conf_(j, m);
          ++covered;
        }
        pooled_sd_[j] = covered > 0 ? std::max(std::sqrt(s2 / covered), sigma_floor_[j]) : kInf;
      }
    }
    for (int i = 0; i < k_; ++i) {
      double l = 0.0;
      for (int j = 0; j < n_; ++j) {
        double sd = sigma_;
        if (variance_ == ObservationVariance::kLwpr) {
          sd = std::max(conf_(j, i), sigma_floor_[j]);
        } else if (variance_ == ObservationVariance::kLwprPooled) {
          sd = std::isfinite(conf_(j, i)) ? pooled_sd_[j]
                                          : kInf;  // +inf: no field of this model is active
        }
        if (!std::isfinite(sd) || !std::isfinite(yhat_(j, i))) {
          l = kNegInf;  // no field active: this model cannot explain the sample
          break;
        }
        const double r = (y[j] - yhat_(j, i)) / sd;
        l += -0.5 * r * r - std::log(sd);
      }
      log_lik_[i] = l;
    }
  }

  const sim::ArmModel& arm_;
  int n_, k_;
  std::vector<std::string> ctx_names_;
  std::vector<std::vector<sim::Payload>> ctx_payloads_;
  int training_iterations_;
  bool true_models_, hmm_temporal_;
  ObservationVariance variance_;
  bool mixture_, train_online_;
  double sigma_;
  learn::LwprConfig config_;
  estimate::HmmModel hmm_;
  estimate::HmmBelief belief_;
  std::vector<learn::LwprModel> models_;
  std::vector<learn::LwprWorkspace> ws_;
  std::vector<std::unique_ptr<sim::DynamicsData>>
      dyn_;  // the true models, per context (models "true")
  std::vector<long> trained_online_;
  VectorUpTo7d kp_, kd_;
  Eigen::VectorXd x_, y_;
  Eigen::MatrixXd yhat_, conf_;  // per model prediction and its bound (nq x K) [N m]
  Eigen::VectorXd log_lik_, log_post_, posterior_;  // (K)
  Eigen::VectorXd sigma_floor_;  // smallest standard deviation per joint (nq) [N m]
  Eigen::VectorXd pooled_sd_;    // variance "lwpr_pooled": the pooled bound per joint (nq) [N m]
  Eigen::MatrixXd record_;       // log-likelihoods of the episode's samples (K x steps)
  long period_steps_;            // control steps of a trajectory period
  double dt_;                    // control period [s]
  long n_observed_ = 0, n_recorded_ = 0;
  int context_ = 0;
  int warnings_ = 0;
};

// hard-assignment EM over unlabeled data from the cell's switching schedule, then online as
// multi-model
class EmSeparationMethod final : public MultiModelMethod {
 public:
  EmSeparationMethod(const harness::MethodContext& ctx, const EmSeparationParams& params)
      : MultiModelMethod(ctx, params.shared),
        em_iterations_(params.em_iterations),
        collect_iterations_(params.collect_iterations),
        epochs_(params.m_step_epochs),
        restarts_(params.em_restarts),
        per_period_init_(params.em_initial == EmInitial::kPeriod),
        coarse_iterations_(std::min(params.em_coarse_iterations, em_iterations_ - 1)),
        fine_config_(config_),
        coarse_config_(config_),
        seed_(ctx.seed) {
    coarse_config_.init_D *= params.em_coarse_scale;
  }

  std::vector<harness::TrainingRequest> TrainingPhases() const override {
    harness::TrainingRequest r;
    r.label = "unlabeled";
    r.iterations = collect_iterations_;
    r.unlabeled_schedule = true;
    return {r};
  }

  void Train(const std::vector<harness::TrainingSet>& sets) override {
    std::vector<const harness::Sample*> data;
    for (const harness::TrainingSet& set : sets) {
      if (!set.request.unlabeled_schedule) continue;
      for (const harness::Sample& s : set.samples) data.push_back(&s);
    }
    const long n = static_cast<long>(data.size());
    Eigen::MatrixXd lik(k_, n);
    double best_score = -std::numeric_limits<double>::infinity();
    std::vector<int> best;
    for (int r = 0; r < restarts_; ++r) {
      // random initial responsibilities, as hard labels (em_initial: per period or per sample)
      Rng rng(seed_, r == 0 ? std::string("em-separation-initial")
                            : "em-separation-initial-" + std::to_string(r));
      std::vector<int> labels(static_cast<std::size_t>(n));
      if (per_period_init_) {
        // a random label per trajectory period, every context taking its share of the periods
        // (a random permutation of 0, 1, ..., K-1, 0, 1, ...): each model then sees the same
        // mix of contexts all along the trajectory, so the symmetry between the models breaks
        // the same way everywhere rather than region by region
        // (blocks shorter than a period when there are more contexts than periods)
        const long periods = std::max<long>(collect_iterations_, k_);
        std::vector<int> order(static_cast<std::size_t>(periods));
        for (long p = 0; p < periods; ++p)
          order[static_cast<std::size_t>(p)] = static_cast<int>(p % k_);
        for (long p = periods - 1; p > 0; --p) {
          std::swap(order[static_cast<std::size_t>(p)],
                    order[static_cast<std::size_t>(rng.Index(static_cast<std::uint64_t>(p + 1)))]);
        }
        for (long t = 0; t < n; ++t) {
          labels[static_cast<std::size_t>(t)] =
              order[static_cast<std::size_t>(std::min(periods - 1, t * periods / n))];
        }
      } else {
        for (int& l : labels) l = static_cast<int>(rng.Index(static_cast<std::uint64_t>(k_)));
      }
      std::vector<std::vector<int>> history(1, labels);
      for (int it = 0; it < em_iterations_; ++it) {
        // coarse to fine: wide receptive fields first (each model nearly global, so that it
        // differs from the other the same way all over the state space), the configured ones after
        config_ = it < coarse_iterations_ ? coarse_config_ : fine_config_;
        // M-step: each model learns the samples assigned to it, in time order
        MStep(data, labels);
        // E-step: reassign every sample to its most likely model, per sample or by Viterbi
        for (long t = 0; t < n; ++t) {
          x_ << data[t]->q, data[t]->qd, data[t]->qdd;
          y_ = data[t]->tau;
          LogLikelihoods(x_, y_);
          lik.col(t) = log_lik_;
        }
        labels = hmm_temporal_ ? estimate::Viterbi(hmm_, lik) : estimate::ColumnArgmax(lik);
        history.push_back(labels);
      }
      // a restart is scored by the hard-EM objective, the log joint probability of its final
      // assignment and the data under its models (with the HMM's transitions when the E-step
      // is temporal; samples that no field of their model covers are left out)
      double score = 0.0;
      for (long t = 0; t < n; ++t) {
        const double l = lik(labels[static_cast<std::size_t>(t)], t);
        if (std::isfinite(l)) score += l;
        if (hmm_temporal_ && t > 0) score += hmm_.log_transition(labels[t - 1], labels[t]);
      }
      scores_.push_back(score);
      if (r == 0 || score > best_score) {
        best_score = score;
        best = labels;
        history_ = std::move(history);
      }
    }
    // the models for control: trained on the final assignment with the configured fields
    config_ = fine_config_;
    MStep(data, best);
  }

  std::vector<std::vector<int>> SeparationHistory() const override { return history_; }

  json Diagnostics() const override {
    json d = MultiModelMethod::Diagnostics();
    d["em_iterations"] = em_iterations_;
    d["em_restart_log_joint"] = scores_;
    return d;
  }

 private:
  void MStep(const std::vector<const harness::Sample*>& data, const std::vector<int>& labels) {
    ResetModels();
    for (int e = 0; e < epochs_; ++e) {
      for (std::size_t t = 0; t < data.size(); ++t) TrainModel(labels[t], *data[t]);
    }
  }

  int em_iterations_, collect_iterations_, epochs_, restarts_;
  bool per_period_init_;
  int coarse_iterations_;                          // the first EM iterations use coarse_config_
  learn::LwprConfig fine_config_, coarse_config_;  // the configured fields; init_D scaled down
  std::vector<double> scores_;                     // final log joint probability of every restart
  std::uint64_t seed_;
  std::vector<std::vector<int>> history_;
};

// the per-key checks passed: the values that must go together, read as the methods read them,
// and the embedded learner configuration
template <typename Params>
std::string CheckAll(const json& params) {
  try {
    Params::Parse(params);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return CheckLwprIdOverrides(params.at("lwpr"));
}

}  // namespace

const harness::EnumNames<ContextModels>& ContextModelsNames() {
  static const harness::EnumNames<ContextModels> names{{"lwpr", ContextModels::kLwpr},
                                                       {"true", ContextModels::kTrue}};
  return names;
}

const harness::EnumNames<TemporalModel>& TemporalModelNames() {
  static const harness::EnumNames<TemporalModel> names{{"hmm", TemporalModel::kHmm},
                                                       {"none", TemporalModel::kNone}};
  return names;
}

const harness::EnumNames<ObservationVariance>& ObservationVarianceNames() {
  static const harness::EnumNames<ObservationVariance> names{
      {"lwpr", ObservationVariance::kLwpr},
      {"lwpr_pooled", ObservationVariance::kLwprPooled},
      {"constant", ObservationVariance::kConstant}};
  return names;
}

const harness::EnumNames<Feedforward>& FeedforwardNames() {
  static const harness::EnumNames<Feedforward> names{{"argmax", Feedforward::kArgmax},
                                                     {"mixture", Feedforward::kMixture}};
  return names;
}

const harness::EnumNames<EmInitial>& EmInitialNames() {
  static const harness::EnumNames<EmInitial> names{{"period", EmInitial::kPeriod},
                                                   {"sample", EmInitial::kSample}};
  return names;
}

namespace {

// `contexts`: optional, the labeled contexts the method is set up for
harness::ParamSpec ContextsSpec() {
  harness::ParamSpec spec = harness::PayloadList(
      "contexts", {}, 1,
      "the contexts the models are trained on (payloads, \"none\" the empty one); given, the "
      "method applies only to a load schedule whose contexts are exactly these (a load none of "
      "its models was trained on is not applicable); absent, to any discrete schedule, trained "
      "on its contexts");
  spec.optional = true;
  return spec;
}

// the load's contexts are those of `contexts`, when given
std::string SameContextsApplicability(const json& params, const json& load) {
  if (!params.contains("contexts")) return "";
  const json& trained = params.at("contexts");
  const std::vector<json> contexts = harness::LoadContexts(load);
  for (const json& c : contexts) {
    const bool known = std::any_of(trained.begin(), trained.end(),
                                   [&](const json& t) { return harness::SameLoad(c, t); });
    if (!known) {
      const std::string name = c.is_object() ? c.value("name", "?") : "none";
      return "has models of its labeled contexts only; the load's context '" + name +
             "' is not one of them";
    }
  }
  for (const json& t : trained) {
    const bool used = std::any_of(contexts.begin(), contexts.end(),
                                  [&](const json& c) { return harness::SameLoad(c, t); });
    if (!used) {
      const std::string name = t.is_object() ? t.value("name", "?") : "none";
      return "estimates the context among the load's contexts, and its labeled context '" + name +
             "' is not one of them";
    }
  }
  return "";
}

}  // namespace

std::vector<harness::ParamSpec> MultiModelParams::Specs() {
  const MultiModelParams d;
  return {
      harness::OneOf("models", d.models, ContextModelsNames(),
                     "\"lwpr\" (learned) or \"true\": each context's model is the simulated arm's "
                     "true inverse dynamics with that context's payloads (a bound for context "
                     "estimation; nothing is learned; needs variance \"constant\")"),
      harness::OneOf("temporal", d.temporal, TemporalModelNames(),
                     "context estimate: \"hmm\" (forward filtering) or \"none\" (per-sample "
                     "posterior)"),
      harness::OneOf("variance", d.variance, ObservationVarianceNames(),
                     "observation variance: \"lwpr\" (each model's own predictive confidence "
                     "bound), \"lwpr_pooled\" (the bounds' mean square over the models covering "
                     "the input, the same for every model) or \"constant\" (sigma)"),
      harness::PositiveNumber("sigma", d.sigma,
                              "the constant observation standard deviation of every joint's "
                              "torque [N m]"),
      harness::NumberInRange("stay_probability", d.stay_probability, {0.0, 1.0},
                             "HMM: probability of staying in a context per step; the rest is "
                             "spread evenly"),
      harness::OneOf("feedforward", d.feedforward, FeedforwardNames(),
                     "feed-forward torque: the most probable context's model or the posterior "
                     "mixture"),
      harness::Bool("train_online", d.train_online,
                    "train the estimated context's model on each sample of the episode"),
      harness::JsonObject("lwpr",
                          "LWPR configuration overriding adaptbench's inverse-dynamics defaults"),
      ContextsSpec(),
  };
}

MultiModelParams MultiModelParams::Parse(const json& params) {
  MultiModelParams p;
  p.models = ContextModelsNames().Parse(params.at("models"));
  p.temporal = TemporalModelNames().Parse(params.at("temporal"));
  p.variance = ObservationVarianceNames().Parse(params.at("variance"));
  p.sigma = params.at("sigma").get<double>();
  p.stay_probability = params.at("stay_probability").get<double>();
  p.feedforward = FeedforwardNames().Parse(params.at("feedforward"));
  p.train_online = params.at("train_online").get<bool>();
  p.lwpr = params.at("lwpr");
  if (p.models == ContextModels::kTrue && p.variance != ObservationVariance::kConstant) {
    throw std::invalid_argument(
        "variance: must be \"constant\" with models \"true\" (the true models give no "
        "confidence bound), got \"" +
        ObservationVarianceNames().Name(p.variance) + "\"");
  }
  return p;
}

json MultiModelParams::ToJson() const {
  return json{{"models", ContextModelsNames().Name(models)},
              {"temporal", TemporalModelNames().Name(temporal)},
              {"variance", ObservationVarianceNames().Name(variance)},
              {"sigma", sigma},
              {"stay_probability", stay_probability},
              {"feedforward", FeedforwardNames().Name(feedforward)},
              {"train_online", train_online},
              {"lwpr", lwpr}};
}

std::vector<harness::ParamSpec> EmSeparationParams::Specs() {
  const EmSeparationParams d;
  std::vector<harness::ParamSpec> specs = MultiModelParams::Specs();
  specs.push_back(harness::IntAtLeast("em_iterations", d.em_iterations, 1,
                                      "EM iterations (M-step, then E-step) over the unlabeled "
                                      "data"));
  specs.push_back(harness::IntAtLeast("collect_iterations", d.collect_iterations, 1,
                                      "trajectory periods of unlabeled data under the schedule"));
  specs.push_back(harness::IntAtLeast(
      "em_restarts", d.em_restarts, 1,
      "EM runs from different random starts; the one with the best hard-EM objective (the log "
      "joint probability of its final assignment and the data) is kept (its iterations are "
      "reported)"));
  specs.push_back(harness::OneOf("em_initial", d.em_initial, EmInitialNames(),
                                 "initial random responsibilities: a random context per "
                                 "trajectory period (\"period\") or per sample (\"sample\")"));
  specs.push_back(harness::IntAtLeast(
      "em_coarse_iterations", d.em_coarse_iterations, 0,
      "coarse to fine: the first EM iterations (at most all but the last) train models with wide "
      "receptive fields, init_D scaled by em_coarse_scale; the final models use the configured "
      "fields"));
  specs.push_back(harness::NumberInRange("em_coarse_scale", d.em_coarse_scale,
                                         {0.0, 1.0, /*lo_open=*/true},
                                         "factor on LWPR's init_D during the coarse EM "
                                         "iterations, in (0, 1]"));
  specs.push_back(harness::IntAtLeast("m_step_epochs", d.m_step_epochs, 1,
                                      "passes of each M-step over the samples assigned to a "
                                      "model"));
  return specs;
}

EmSeparationParams EmSeparationParams::Parse(const json& params) {
  EmSeparationParams p;
  p.shared = MultiModelParams::Parse(params);
  p.em_iterations = params.at("em_iterations").get<int>();
  p.collect_iterations = params.at("collect_iterations").get<int>();
  p.em_restarts = params.at("em_restarts").get<int>();
  p.em_initial = EmInitialNames().Parse(params.at("em_initial"));
  p.em_coarse_iterations = params.at("em_coarse_iterations").get<int>();
  p.em_coarse_scale = params.at("em_coarse_scale").get<double>();
  p.m_step_epochs = params.at("m_step_epochs").get<int>();
  return p;
}

json EmSeparationParams::ToJson() const {
  json j = shared.ToJson();
  j["em_iterations"] = em_iterations;
  j["collect_iterations"] = collect_iterations;
  j["em_restarts"] = em_restarts;
  j["em_initial"] = EmInitialNames().Name(em_initial);
  j["em_coarse_iterations"] = em_coarse_iterations;
  j["em_coarse_scale"] = em_coarse_scale;
  j["m_step_epochs"] = m_step_epochs;
  return j;
}

harness::MethodInfo MultiModelMethodInfo() {
  harness::MethodInfo info;
  info.name = "multi-model";
  info.description =
      "one LWPR model per known context trained on labeled phases; the context estimated online "
      "from the "
      "models' likelihoods (optionally HMM-filtered) picks the feed-forward and the trained model";
  info.params = MultiModelParams::Specs();
  info.check_all = CheckAll<MultiModelParams>;
  info.applicability = [](const json& params, const json& load) {
    const std::string discrete = harness::DiscreteContextsApplicability(load);
    return discrete.empty() ? SameContextsApplicability(params, load) : discrete;
  };
  info.make = [](const harness::MethodContext& ctx) {
    return std::make_unique<MultiModelMethod>(ctx, MultiModelParams::Parse(ctx.params));
  };
  return info;
}

harness::MethodInfo EmSeparationMethodInfo() {
  harness::MethodInfo info;
  info.name = "em-separation";
  info.description =
      "contexts unlabeled: hard-assignment EM separates data recorded under the switching schedule "
      "into K "
      "LWPR models (random initial responsibilities), then online control and training as "
      "multi-model";
  info.params = EmSeparationParams::Specs();
  info.check_all = CheckAll<EmSeparationParams>;
  info.applicability = [](const json& params, const json& load) {
    const std::string discrete = harness::DiscreteContextsApplicability(load);
    if (!discrete.empty()) return discrete;
    const std::string type = load.value("type", "");
    if (type != "random_switch") {
      return "separates unlabeled data recorded under random switching among contexts; the " +
             type + " load schedule does not switch among them";
    }
    return SameContextsApplicability(params, load);
  };
  info.make = [](const harness::MethodContext& ctx) {
    return std::make_unique<EmSeparationMethod>(ctx, EmSeparationParams::Parse(ctx.params));
  };
  return info;
}

}  // namespace adb::methods
