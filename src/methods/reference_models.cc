#include "methods/reference_models.h"

#include <limits>
#include <utility>

#include "common/config_error.h"
#include "methods/lwpr_id.h"

namespace adb::methods {

std::string CheckReferenceModelLwpr(const nlohmann::json& params) {
  if (!params.contains("lwpr") || params.value("models", std::string()) == "true") return "";
  return CheckLwprIdOverrides(params.at("lwpr"));
}

ReferenceModels::ReferenceModels(const harness::MethodContext& ctx,
                                 std::vector<std::vector<sim::Payload>> loads,
                                 std::vector<std::string> names,
                                 const ReferenceModelSettings& settings)
    : arm_(*ctx.arm),
      n_(ctx.arm->nq),
      loads_(std::move(loads)),
      names_(std::move(names)),
      settings_(settings),
      period_steps_(ctx.period_steps),
      dt_(ctx.dt),
      x_(3 * ctx.arm->nq) {
  if (settings_.training_iterations <= 0) settings_.training_iterations = ctx.training_iterations;
  // an online phase opens with its PD periods: more of them than the phase has is a mistake,
  // but for the default, which a short phase (1 or 2 periods) runs under PD throughout
  if (settings_.online && !settings_.true_models &&
      settings_.pd_iterations > settings_.training_iterations &&
      settings_.pd_iterations != ReferenceModelSettings{}.pd_iterations) {
    throw ConfigError("", "method.params.training_pd_iterations",
                      std::to_string(settings_.pd_iterations) +
                          " periods of PD are more than the training phase's " +
                          std::to_string(settings_.training_iterations) +
                          " (training_iterations, or the episode's when 0)");
  }
  const int m = size();
  if (settings_.true_models) {
    for (int i = 0; i < m; ++i) {
      dyn_.push_back(std::make_unique<sim::DynamicsData>(arm_));
      sim::SetPayloads(arm_, dyn_.back().get(), loads_[i]);
    }
  } else {
    config_ = MakeLwprIdConfig(ctx, settings_.lwpr);
    for (int i = 0; i < m; ++i) models_.emplace_back(config_);
    for (int i = 0; i < m; ++i) ws_.emplace_back(models_[i]);
  }
  tau_.resize(n_);
  conf_.resize(n_);
  err_.assign(m, Eigen::VectorXd::Zero(n_));
  sum_.assign(m, Eigen::VectorXd::Zero(n_));
  sum2_.assign(m, Eigen::VectorXd::Zero(n_));
  count_.assign(m, 0);
  seen_.assign(m, 0);
}

std::vector<harness::TrainingRequest> ReferenceModels::TrainingPhases() const {
  std::vector<harness::TrainingRequest> r;
  if (settings_.true_models) return r;
  for (int i = 0; i < size(); ++i) {
    harness::TrainingRequest t{names_[i], loads_[i], -1, settings_.training_iterations};
    t.online = settings_.online;
    t.pd_iterations = settings_.pd_iterations;
    r.push_back(t);
  }
  return r;
}

void ReferenceModels::Train(const std::vector<harness::TrainingSet>& sets) {
  if (settings_.true_models || settings_.online) return;
  for (std::size_t i = 0; i < sets.size() && i < models_.size(); ++i) {
    for (const harness::Sample& s : sets[i].samples) Learn(static_cast<int>(i), s);
  }
}

void ReferenceModels::ObserveTraining(int phase, const harness::Sample& s) {
  if (phase >= 0 && phase < static_cast<int>(models_.size())) Learn(phase, s);
}

bool ReferenceModels::PhaseFeedforward(const harness::ControlInput& in, VectorUpTo7d* tau_ff) {
  const int i = in.training_phase;
  if (i < 0 || i >= static_cast<int>(models_.size())) return false;
  tau_ff->setZero(n_);
  if (in.feedforward_enabled) {
    x_ << in.q_des, in.qd_des, in.qdd_des;
    learn::Predict(models_[i], &ws_[i], x_, tau_);
    if (tau_.allFinite()) *tau_ff = tau_;
  }
  return true;
}

void ReferenceModels::Predict(const Eigen::Ref<const Eigen::VectorXd>& x, estimate::ModelOutputs* G,
                              estimate::ModelOutputs* conf) {
  const auto q = x.segment(0, n_), qd = x.segment(n_, n_), qdd = x.segment(2 * n_, n_);
  for (int i = 0; i < size(); ++i) {
    if (settings_.true_models) {
      sim::InverseDynamics(arm_, dyn_[i].get(), q, qd, qdd, tau_);
      if (conf != nullptr) conf->col(i).setZero();
    } else if (conf != nullptr) {
      learn::Predict(models_[i], &ws_[i], x, tau_, conf_);
      conf->col(i) = conf_;
    } else {
      learn::Predict(models_[i], &ws_[i], x, tau_);
    }
    G->col(i) = tau_;
  }
}

void ReferenceModels::Learn(int i, const harness::Sample& s) {
  x_ << s.q, s.qd, s.qdd;
  const long k = seen_[i]++;
  if (k % 2 == 0) {
    learn::Update(config_, &models_[i], &ws_[i], x_, s.tau);
    return;
  }
  if (k < static_cast<long>(settings_.training_iterations - 1) * period_steps_) return;
  learn::Predict(models_[i], &ws_[i], x_, tau_);
  err_[i].array() += (s.tau - tau_).array().square();
  sum_[i] += s.tau;
  sum2_[i].array() += s.tau.array().square();
  ++count_[i];
}

int ReferenceModels::rejected() const {
  int rejected = 0;
  for (const learn::LwprModel& m : models_) rejected += static_cast<int>(m.n_rejected);
  return rejected;
}

nlohmann::json ReferenceModels::Diagnostics() const {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < size(); ++i) {
    nlohmann::json r{{"name", names_[i]}};
    if (!models_.empty()) {
      r["updates"] = models_[i].n_data;
      nlohmann::json fields = nlohmann::json::array();
      for (int o = 0; o < n_; ++o) fields.push_back(models_[i].n_rf(o));
      r["fields"] = fields;
      if (count_[i] > 1) {
        const double c = static_cast<double>(count_[i]);
        const Eigen::ArrayXd var =
            (sum2_[i].array() / c - (sum_[i].array() / c).square()).max(1e-12);
        r["nmse"] = ((err_[i].array() / c) / var).mean();
      }
    }
    out.push_back(r);
  }
  return out;
}

harness::MethodCosts ReferenceModels::Costs() const {
  harness::MethodCosts c = harness::TrainingDataCosts(TrainingPhases(), period_steps_, dt_);
  if (settings_.true_models) harness::Privilege(&c, "true dynamics under the references");
  c.models = settings_.true_models ? 0 : size();
  for (const learn::LwprModel& m : models_) c.parameters += LwprStateSize(m);
  return c;
}

}  // namespace adb::methods
