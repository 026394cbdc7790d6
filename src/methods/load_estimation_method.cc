// Load estimation (paper 001): `load-est` turns m LWPR models learned under reference loads of
// known inertial parameters into the regressor of the compound link (001 eq. 13), estimates the
// current load online by least squares or RLS and controls with tau = Y^(x_des) [1, pi^] + PD
// (eq. 14); `load-est-unlabeled` does the same from l + 1 models without their parameters (eq.
// 18), estimating a transformed load; `adaptive-analytic` is the classic adaptive baseline on the
// arm's true analytic regressor (001 §II).
//
// Which parameters are estimated: by default those the desired trajectory identifies, from the
// SVD of the analytic regressor stacked over one period (001 §II-A); or a given list.

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <stdexcept>

#include "estimate/consistent_estimator.h"
#include "estimate/identifiability.h"
#include "estimate/least_squares.h"
#include "estimate/reference_regressor.h"
#include "harness/load_schedule.h"
#include "methods/builtin.h"
#include "methods/feedback.h"
#include "methods/multi_model_params.h"
#include "methods/reference_models.h"
#include "sim/dynamics.h"

namespace adb::methods {
namespace {

using nlohmann::json;

enum class Estimator { kLs, kRls, kConsistent };
const harness::EnumNames<Estimator>& EstimatorNames() {
  static const harness::EnumNames<Estimator> names{
      {"ls", Estimator::kLs}, {"rls", Estimator::kRls}, {"consistent", Estimator::kConsistent}};
  return names;
}

// the consistent estimator's settings (optional parameters: absent, these defaults)
struct ConsistentParams {
  double process_std = 1e-2;                 // share of the prior's standard deviation per update
  std::vector<double> observation_std{0.1};  // [N m], one for every joint or one per joint
  double prior_std = 1.0;                    // factor on the prior's standard deviations
  int iterations = 1;                        // Gauss-Newton iterations per update
  double noise_memory = 1000.0;              // updates; 0: observation_std alone
};

// "observation_std": a positive number or a non-empty list of positive numbers [N m]
std::string CheckObservationStd(const json& v) {
  auto positive = [](const json& x) {
    return x.is_number() && x.get<double>() > 0.0 && std::isfinite(x.get<double>());
  };
  if (positive(v)) return "";
  if (v.is_array() && !v.empty() && std::all_of(v.begin(), v.end(), positive)) return "";
  return "must be a positive number or a non-empty list of positive numbers (one per joint) "
         "[N m], got " +
         v.dump();
}

// where the regressor comes from
enum class Regressor {
  kLabeled,    // load-est: reference models with known parameters (eq. 13)
  kUnlabeled,  // load-est-unlabeled: l + 1 reference models, A Pi~ upper triangular (eq. 18)
  kAnalytic,   // adaptive-analytic: the true analytic regressor of the compound link
};

// The parameters of the three methods (the analytic one has no references, models or lwpr).
struct LoadEstParams {
  std::vector<json> reference_loads;  // canonical payload objects (the sweep parser resolves)
  int training_iterations = 0;        // per reference load; 0: the episode's
  bool online_training = true;        // composite control with the model being learned
  int training_pd_iterations = 3;     // periods of pure PD first in each reference phase
  std::string link;                   // the estimated link; "": the last moving link
  Estimator estimator = Estimator::kLs;
  double forgetting = 0.999;
  json parameters = "identifiable";
  double ridge = 1e-6;
  ContextModels models = ContextModels::kLwpr;
  json lwpr = json::object();
  ConsistentParams consistent;

  static LoadEstParams Parse(const json& params, Regressor regressor) {
    LoadEstParams p;
    if (regressor != Regressor::kAnalytic) {
      for (const json& r : params.at("reference_loads")) p.reference_loads.push_back(r);
      p.training_iterations = params.at("training_iterations").get<int>();
      p.online_training = params.at("online_training").get<bool>();
      p.training_pd_iterations = params.at("training_pd_iterations").get<int>();
      p.models = ContextModelsNames().Parse(params.at("models"));
      p.lwpr = params.at("lwpr");
    }
    p.link = params.at("link").get<std::string>();
    p.estimator = EstimatorNames().Parse(params.at("estimator"));
    p.forgetting = params.at("forgetting").get<double>();
    p.ridge = params.at("ridge").get<double>();
    if (regressor != Regressor::kUnlabeled) p.parameters = params.at("parameters");
    p.consistent.process_std = params.value("process_std", p.consistent.process_std);
    if (params.contains("observation_std")) {
      const json& o = params.at("observation_std");
      p.consistent.observation_std =
          o.is_array() ? o.get<std::vector<double>>() : std::vector<double>{o.get<double>()};
    }
    p.consistent.prior_std = params.value("prior_std", p.consistent.prior_std);
    p.consistent.iterations = params.value("iterations", p.consistent.iterations);
    p.consistent.noise_memory = params.value("noise_memory", p.consistent.noise_memory);
    if (p.estimator == Estimator::kConsistent && regressor == Regressor::kUnlabeled) {
      throw std::invalid_argument(
          "estimator: \"consistent\" estimates a body's ten inertial parameters; "
          "load-est-unlabeled estimates a transformed load (use \"ls\" or \"rls\")");
    }
    return p;
  }
};

// "parameters": "identifiable" or a list of distinct inertial parameter names
std::string CheckParameterList(const json& v) {
  if (v.is_string()) {
    return v.get<std::string>() == "identifiable"
               ? ""
               : "must be \"identifiable\" or a list of parameter names, got " + v.dump();
  }
  if (!v.is_array() || v.empty()) {
    return "must be \"identifiable\" or a non-empty list of parameter names, got " + v.dump();
  }
  std::set<std::string> seen;
  for (std::size_t i = 0; i < v.size(); ++i) {
    bool known = false;
    for (const char* name : harness::kInertialParamNames) {
      known = known || (v[i].is_string() && v[i].get<std::string>() == name);
    }
    if (!known) {
      std::string names;
      for (const char* name : harness::kInertialParamNames) {
        names += (names.empty() ? "" : ", ") + std::string(name);
      }
      return "[" + std::to_string(i) + "]: unknown parameter " + v[i].dump() + " (known: " + names +
             ")";
    }
    if (!seen.insert(v[i].get<std::string>()).second) {
      return "[" + std::to_string(i) + "]: " + v[i].dump() + " is listed twice";
    }
  }
  return "";
}

std::vector<harness::ParamSpec> LoadEstSpecs(Regressor regressor) {
  std::vector<harness::ParamSpec> specs;
  if (regressor != Regressor::kAnalytic) {
    specs.push_back(harness::PayloadList(
        "reference_loads",
        regressor == Regressor::kLabeled
            ? std::vector<std::string>{"ref_load_a", "ref_load_b", "ref_load_c", "ref_load_d",
                                       "ref_load_e", "ref_load_f"}
            : std::vector<std::string>{"ref_load_a", "ref_load_b", "ref_load_c", "ref_load_d"},
        2,
        regressor == Regressor::kLabeled
            ? "the loads the reference models are learned under, with known parameters"
            : "the loads the l + 1 reference models are learned under; their parameters are not "
              "used"));
    specs.push_back(harness::IntAtLeast(
        "training_iterations", 0, 0,
        "trajectory periods of training per reference load; 0: the episode's training_iterations"));
    specs.push_back(harness::Bool(
        "online_training", true,
        "each reference model learns online in its phase and, after training_pd_iterations "
        "periods of PD, gives the feed-forward (the paper's protocol); false: pure PD throughout, "
        "learned after the phase"));
    specs.push_back(
        harness::IntAtLeast("training_pd_iterations", 3, 0,
                            "periods of pure PD at the start of each online reference phase"));
    specs.push_back(harness::OneOf(
        "models", ContextModels::kLwpr, ContextModelsNames(),
        "the reference models: learned (lwpr) or the arm's true dynamics under each load (true)"));
    specs.push_back(harness::JsonObject("lwpr", "LWPR configuration overrides"));
  }
  specs.push_back({"link",
                   "",
                   "the moving link whose parameters (with its loads) are estimated; "
                   "empty: the last",
                   {}});
  specs.push_back(harness::OneOf(
      "estimator", Estimator::kLs, EstimatorNames(),
      "batch least squares (stationary loads), RLS with forgetting, or consistent: an extended "
      "Kalman filter on the log-Cholesky coordinates of the link with its load, every estimate a "
      "physically consistent body (random walk, prior at the nominal body)"));
  specs.push_back(harness::NumberInRange("forgetting", 0.999, {0.0, 1.0, true, false},
                                         "RLS forgetting factor lambda; memory 1 / (1 - lambda)"));
  specs.push_back(harness::NumberInRange(
      "ridge", 1e-6, {0.0, 1e6, false, false},
      "weight of the prior (the references' mean) in scaled units; keeps unexcited directions"));
  if (regressor != Regressor::kUnlabeled) {
    // the consistent estimator's settings: optional, so that no existing cell's id changes
    auto optional = [&](harness::ParamSpec spec) {
      spec.optional = true;
      specs.push_back(std::move(spec));
    };
    optional(harness::NumberInRange(
        "process_std", 1e-2, {0.0, 1.0, false, true},
        "consistent: the random walk's standard deviation per update as a share of the prior's "
        "(the continuous analogue of forgetting)"));
    harness::ParamSpec obs{"observation_std", 0.1,
                           "consistent: the standard deviation of the torque residual per joint "
                           "[N m], one number for every joint or a list of one per joint",
                           CheckObservationStd};
    obs.any_kind = true;
    optional(obs);
    optional(harness::PositiveNumber(
        "prior_std", 1.0,
        "consistent: factor on the prior's standard deviations about the nominal body (log mass "
        "2, log size 1, centre of mass max(0.1 m, its distance from the origin))"));
    optional(harness::NumberInRange(
        "noise_memory", 1000.0, {0.0, 1e9, false, false},
        "consistent: the memory in updates of each joint's innovation mean square, which floors "
        "its observation variance (the residual's actual spread); 0: observation_std alone"));
    optional(harness::IntAtLeast(
        "iterations", 1, 1, "consistent: Gauss-Newton iterations (linearisations) per update"));
    harness::ParamSpec p{"parameters", "identifiable",
                         "the parameters estimated: those the trajectory identifies (SVD of the "
                         "analytic regressor) and the reference loads differ in, or a list of "
                         "names (m, mcx, ..., izz)",
                         CheckParameterList};
    p.any_kind = true;
    specs.push_back(p);
  }
  return specs;
}

// floors of the parameters' scales by unit: kg, kg m, kg m^2
double ScaleFloor(int param) { return param == 0 ? 0.1 : param < 4 ? 0.01 : 1e-3; }

class LoadEstimationMethod final : public harness::Method {
 public:
  LoadEstimationMethod(const harness::MethodContext& ctx, const LoadEstParams& params,
                       Regressor regressor)
      : arm_(*ctx.arm),
        n_(ctx.arm->nq),
        regressor_(regressor),
        kp_(ctx.kp),
        kd_(ctx.kd),
        dyn_nominal_(arm_),
        x_(3 * n_) {
    ResolveLink(params.link);
    ClassifyOnDesiredTrajectory(ctx.desired_states);
    AttachReferences(params.reference_loads);
    ChooseParameters(params.parameters, params.estimator);
    if (regressor_ == Regressor::kLabeled) BuildLabeledRegressor();
    MakeEstimator(params);
    // the models
    if (regressor_ != Regressor::kAnalytic) {
      ReferenceModelSettings settings;
      settings.true_models = params.models == ContextModels::kTrue;
      settings.lwpr = params.lwpr;
      settings.training_iterations = params.training_iterations;
      settings.online = params.online_training;
      settings.pd_iterations = params.training_pd_iterations;
      models_ = std::make_unique<ReferenceModels>(ctx, ref_payloads_, ref_names_, settings);
    }
    G_.resize(n_, static_cast<Eigen::Index>(ref_payloads_.size()));
    Y_.resize(n_, 1 + p_);
    Yp_.resize(n_, p_);
    Y10_.resize(n_, harness::kNumInertialParams);
    r_.resize(n_);
    tau_.resize(n_);
    learned_acc_ = std::make_unique<estimate::IdentifiabilityAccumulator>(p_);
  }

  std::vector<harness::TrainingRequest> TrainingPhases() const override {
    return models_ ? models_->TrainingPhases() : std::vector<harness::TrainingRequest>{};
  }

  void Train(const std::vector<harness::TrainingSet>& sets) override {
    if (models_) models_->Train(sets);
  }

  void ObserveTraining(int phase, const harness::Sample& s) override {
    if (models_) models_->ObserveTraining(phase, s);
  }

  void Control(const harness::ControlInput& in, harness::ControlOutput* out) override {
    out->tau_ff.setZero(n_);
    if (models_ && models_->PhaseFeedforward(in, &out->tau_ff)) {
      // an online reference phase: composite control with the model being learned
    } else if (in.feedforward_enabled) {
      x_ << in.q_des, in.qd_des, in.qdd_des;
      RegressorAt(x_);
      out->tau_ff.noalias() = Y_.col(0) + Y_.rightCols(p_) * theta_;
      warnings_ += ZeroIfNonFinite(&out->tau_ff);
    }
    PdFeedback(kp_, kd_, in.gain_scale, in, &out->tau_fb);
  }

  bool Observe(const harness::Sample& s, bool train,
               Eigen::Ref<Eigen::VectorXd> predicted) override {
    x_ << s.q, s.qd, s.qdd;
    RegressorAt(x_);
    if (train) {
      r_ = s.tau - Y_.col(0);
      Yp_ = Y_.rightCols(p_);
      if (consistent_) {
        // the ten columns of the body, zero where a parameter is held (pinned)
        Y10_.setZero();
        for (int k = 0; k < p_; ++k) Y10_.col(chosen_[k]) = Yp_.col(k);
        consistent_->Update(Y10_, r_, sigma_);
        for (int k = 0; k < p_; ++k) theta_[k] = consistent_->estimate()[chosen_[k]];
      } else {
        ls_->Update(Yp_, r_);
        ls_->Estimate(theta_);
      }
      learned_acc_->Add(Yp_);
      return false;
    }
    predicted.noalias() = Y_.col(0) + Y_.rightCols(p_) * theta_;
    return true;
  }

  std::vector<harness::EstimatedQuantity> EstimatedQuantities() const override {
    if (regressor_ == Regressor::kUnlabeled) {
      return {harness::VectorQuantity("transformed_load", p_)};
    }
    std::vector<harness::EstimatedQuantity> q;
    for (const int k : chosen_) q.push_back(harness::LoadParamQuantity(link_name_, k));
    return q;
  }

  void ReadEstimates(Eigen::Ref<Eigen::VectorXd> values) const override { values = theta_; }

  // the body the estimate implies: the held parameters at their assumed values
  bool ReadLoadBody(Eigen::Ref<Eigen::VectorXd> pi) const override {
    if (regressor_ == Regressor::kUnlabeled) return false;
    if (consistent_) {
      pi = consistent_->estimate();
      return true;
    }
    pi = held_;
    for (int k = 0; k < p_; ++k) pi[chosen_[k]] = theta_[k];
    return true;
  }

  int warnings() const override { return warnings_ + (models_ ? models_->rejected() : 0); }

  // the reference models' data and size, and the estimator's p parameters with their square-root
  // information (p (p + 1) / 2); the analytic regressor knows the arm (privileged)
  harness::MethodCosts Costs() const override {
    harness::MethodCosts c = models_ ? models_->Costs() : harness::MethodCosts{};
    if (!models_) harness::Privilege(&c, "true analytic regressor");
    c.online = true;
    const long n = consistent_ ? harness::kNumInertialParams : p_;
    c.parameters += n + n * (n + 1) / 2;
    return c;
  }

  json Diagnostics() const override {
    json d;
    d["link"] = link_name_;
    d["identifiability"]["analytic"] = ToJson(analytic_id_, AllNames());
    if (regressor_ == Regressor::kUnlabeled) {
      std::vector<std::string> names;
      for (int k = 0; k < p_; ++k) names.push_back("transformed_load[" + std::to_string(k) + "]");
      d["identifiability"]["estimated"] = ToJson(learned_acc_->Classify(), names);
    } else {
      d["estimated_parameters"] = ChosenNameList();
      d["identifiability"]["estimated"] = ToJson(learned_acc_->Classify(), ChosenNameList());
    }
    if (ref_) {
      if (models_) d["references"] = models_->Diagnostics();
      d["reference_singular_values"] =
          std::vector<double>(ref_->singular_values().data(),
                              ref_->singular_values().data() + ref_->singular_values().size());
    }
    if (consistent_) {
      d["updates"] = consistent_->updates();
      d["skipped_rows"] = consistent_->skipped();
    } else {
      d["updates"] = ls_->updates();
    }
    return d;
  }

 private:
  // the estimated link
  void ResolveLink(const std::string& name) {
    link_ = name.empty() ? n_ - 1 : arm_.FindLink(name);
    if (link_ < 0) {
      std::string names;
      for (const auto& l : arm_.links) names += (names.empty() ? "" : ", ") + l.name;
      throw std::invalid_argument("link: '" + name +
                                  "' is not a link of the robot (its moving links: " + names + ")");
    }
    link_name_ = arm_.links[link_].name;
    own_ = sim::LinkInertialParameters(arm_, {}, link_);
  }

  // which parameters the desired trajectory identifies, on the analytic regressor
  void ClassifyOnDesiredTrajectory(const Eigen::MatrixXd& desired) {
    estimate::IdentifiabilityAccumulator acc(harness::kNumInertialParams);
    MatrixUpTo7x10d Y;
    for (Eigen::Index k = 0; k < desired.cols(); ++k) {
      const auto s = desired.col(k);
      sim::LinkRegressor(arm_, &dyn_nominal_, link_, s.segment(0, n_), s.segment(n_, n_),
                         s.segment(2 * n_, n_), &Y);
      acc.Add(Y);
    }
    analytic_id_ = acc.Classify();
  }

  // the reference loads (all on the estimated link) and the compound link's parameters under each
  void AttachReferences(const std::vector<json>& reference_loads) {
    const int m = static_cast<int>(reference_loads.size());
    for (int i = 0; i < m; ++i) {
      const std::vector<sim::Payload> p = harness::AttachCanonicalPayload(arm_, reference_loads[i]);
      if (p.size() != 1 || p[0].link != link_) {
        throw std::invalid_argument("reference_loads[" + std::to_string(i) + "]: '" + p[0].name +
                                    "' sits on link '" + arm_.links[p[0].link].name +
                                    "', not on the estimated link '" + link_name_ + "'");
      }
      ref_payloads_.push_back(p);
      ref_names_.push_back(p[0].name);
    }
    // the compound link's parameters under each reference (10 x m)
    ref_params_.resize(harness::kNumInertialParams, m);
    for (int i = 0; i < m; ++i) {
      ref_params_.col(i) = sim::LinkInertialParameters(arm_, ref_payloads_[i], link_);
    }
  }

  // the estimated parameters: the unlabeled references' transformed ones, the identifiable ones
  // the references differ in, or the given list
  void ChooseParameters(const json& parameters, Estimator estimator) {
    const int m = static_cast<int>(ref_payloads_.size());
    if (regressor_ == Regressor::kUnlabeled) {
      ref_ = std::make_unique<estimate::ReferenceRegressor>(
          estimate::ReferenceRegressor::Unlabeled(m));
      p_ = m - 1;
    } else {
      if (parameters.is_string() && estimator == Estimator::kConsistent &&
          regressor_ == Regressor::kAnalytic) {
        // the consistent estimator's body: all ten (its prior holds what the trajectory does not
        // excite)
        for (int k = 0; k < harness::kNumInertialParams; ++k) chosen_.push_back(k);
      } else if (parameters.is_string()) {
        // identifiable, and (with references) one in which the references differ: the others
        // stay at the references' common value, inside the load-free part
        for (const int k : analytic_id_.identifiable()) {
          if (regressor_ == Regressor::kAnalytic || ReferencesDiffer(k)) chosen_.push_back(k);
        }
        if (chosen_.empty()) {
          throw std::invalid_argument(
              "parameters: the trajectory identifies no parameter of link '" + link_name_ +
              "' in which the reference loads differ");
        }
      } else {
        for (const json& name : parameters) {
          for (int k = 0; k < harness::kNumInertialParams; ++k) {
            if (name.get<std::string>() == harness::kInertialParamNames[k]) chosen_.push_back(k);
          }
        }
      }
      p_ = static_cast<int>(chosen_.size());
    }
  }

  // eq. 13's weights from the references' chosen parameters; a parameter left out must not
  // differ between the references, unless it has no effect
  void BuildLabeledRegressor() {
    const int m = static_cast<int>(ref_payloads_.size());
    for (int k = 0; k < harness::kNumInertialParams; ++k) {
      const bool chosen = std::find(chosen_.begin(), chosen_.end(), k) != chosen_.end();
      if (chosen || !ReferencesDiffer(k) ||
          analytic_id_.classes[k] == estimate::Identifiability::kUnidentifiable) {
        continue;
      }
      throw std::invalid_argument(
          std::string("parameters: the reference loads differ in ") +
          harness::kInertialParamNames[k] + ", which moves the torques (" +
          estimate::IdentifiabilityName(analytic_id_.classes[k]) +
          ") but is not estimated: estimate it too, or give references equal in it");
    }
    Eigen::MatrixXd P(p_, m);
    for (int k = 0; k < p_; ++k) P.row(k) = ref_params_.row(chosen_[k]);
    try {
      ref_ =
          std::make_unique<estimate::ReferenceRegressor>(estimate::ReferenceRegressor::Labeled(P));
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("reference_loads: ") + e.what() + " (estimating " +
                                  ChosenNames() + ")");
    }
  }

  // the estimator, with its prior (the link's own parameters, or the references' mean) and scales
  void MakeEstimator(const LoadEstParams& params) {
    Eigen::VectorXd mean(p_), scale(p_);
    if (regressor_ == Regressor::kAnalytic) {
      for (int k = 0; k < p_; ++k) {
        mean[k] = own_[chosen_[k]];
        scale[k] = std::max(std::abs(mean[k]), ScaleFloor(chosen_[k]));
      }
    } else {
      const Eigen::MatrixXd refs = ref_->references().bottomRows(p_);
      mean = refs.rowwise().mean();
      for (int k = 0; k < p_; ++k) {
        const double spread = (refs.row(k).array() - mean[k]).abs().maxCoeff();
        const double floor = regressor_ == Regressor::kUnlabeled ? 1e-3 : ScaleFloor(chosen_[k]);
        scale[k] = std::max({spread, 0.1 * std::abs(mean[k]), floor});
      }
    }
    // the values of the parameters not estimated: the link's own, or the references' common
    held_ = regressor_ == Regressor::kAnalytic || ref_params_.cols() == 0
                ? Eigen::VectorXd(own_)
                : Eigen::VectorXd(ref_params_.rowwise().mean());
    theta_ = mean;
    if (params.estimator == Estimator::kConsistent) {
      MakeConsistentEstimator(params.consistent);
      return;
    }
    estimate::LeastSquaresOptions options;
    options.forgetting = params.estimator == Estimator::kRls ? params.forgetting : 1.0;
    options.ridge = params.ridge;
    ls_ = std::make_unique<estimate::SqrtInformationLeastSquares>(p_, options, mean, scale);
  }

  // the consistent estimator on the whole body: its prior the nominal body (the link alone, or
  // the references' mean, a consistent body as a mean of consistent ones), the parameters not
  // estimated pinned at their values
  void MakeConsistentEstimator(const ConsistentParams& cp) {
    const estimate::InertialVector nominal = held_;
    estimate::LogCholeskyVector theta0;
    if (!estimate::LogCholeskyFromParams(nominal, &theta0)) {
      throw std::invalid_argument("estimator: the nominal body of link '" + link_name_ +
                                  "' (its prior) is not physically consistent");
    }
    // standard deviations: log mass 2 (alpha 1), log size 1, shape as the size, the centre of
    // mass max(0.1 m, its distance from the origin)
    const double size = std::exp(theta0.segment<3>(estimate::kLogCholeskyD).mean());
    const double com = std::max(0.1, theta0.segment<3>(estimate::kLogCholeskyT).norm());
    estimate::LogCholeskyVector sd;
    sd << 1.0, 1.0, 1.0, 1.0, size, size, size, com, com, com;
    estimate::ConsistentEstimatorOptions options;
    options.process_std = cp.process_std;
    options.iterations = cp.iterations;
    options.noise_memory = cp.noise_memory;
    consistent_ =
        std::make_unique<estimate::ConsistentInertiaEstimator>(nominal, cp.prior_std * sd, options);
    for (int k = 0; k < harness::kNumInertialParams; ++k) {
      if (std::find(chosen_.begin(), chosen_.end(), k) != chosen_.end()) continue;
      consistent_->Pin(k, held_[k], 1e-3 * ScaleFloor(k));
    }
    if (cp.observation_std.size() != 1 && static_cast<int>(cp.observation_std.size()) != n_) {
      throw std::invalid_argument("observation_std: " + std::to_string(cp.observation_std.size()) +
                                  " values for a robot of " + std::to_string(n_) +
                                  " joints (give one, or one per joint)");
    }
    sigma_.resize(n_);
    for (int j = 0; j < n_; ++j) {
      sigma_[j] = cp.observation_std[cp.observation_std.size() == 1 ? 0 : j];
    }
    for (int k = 0; k < p_; ++k) theta_[k] = consistent_->estimate()[chosen_[k]];
  }

  // Y_ = [c^, Y^_S] at x
  void RegressorAt(const Eigen::Ref<const Eigen::VectorXd>& x) {
    const auto q = x.segment(0, n_), qd = x.segment(n_, n_), qdd = x.segment(2 * n_, n_);
    if (regressor_ == Regressor::kAnalytic) {
      sim::InverseDynamics(arm_, &dyn_nominal_, q, qd, qdd, tau_);
      sim::LinkRegressor(arm_, &dyn_nominal_, link_, q, qd, qdd, &Y10_);
      Y_.col(0) = tau_;
      for (int k = 0; k < p_; ++k) {
        Y_.col(1 + k) = Y10_.col(chosen_[k]);
        Y_.col(0) -= Y10_.col(chosen_[k]) * own_[chosen_[k]];
      }
      return;
    }
    models_->Predict(x, &G_);
    if (!G_.allFinite()) {
      // an input outside every field of some model: no regressor there
      Y_.setZero();
      ++warnings_;
      return;
    }
    ref_->Apply(G_, Y_);
  }

  // whether reference loads differ in parameter k of the compound link
  bool ReferencesDiffer(int k) const {
    if (ref_params_.cols() == 0) return false;
    const auto v = ref_params_.row(k).array();
    return v.maxCoeff() - v.minCoeff() > 1e-9 * std::max(v.abs().maxCoeff(), ScaleFloor(k));
  }

  std::vector<std::string> AllNames() const {
    return {std::begin(harness::kInertialParamNames), std::end(harness::kInertialParamNames)};
  }
  std::vector<std::string> ChosenNameList() const {
    std::vector<std::string> names;
    for (const int k : chosen_) names.push_back(harness::kInertialParamNames[k]);
    return names;
  }
  std::string ChosenNames() const {
    std::string s;
    for (const std::string& n : ChosenNameList()) s += (s.empty() ? "" : ", ") + n;
    return s;
  }
  static json ToJson(const estimate::IdentifiabilityReport& r,
                     const std::vector<std::string>& names) {
    json classes = json::object();
    for (std::size_t k = 0; k < r.classes.size() && k < names.size(); ++k) {
      classes[names[k]] = estimate::IdentifiabilityName(r.classes[k]);
    }
    return json{{"classes", classes},
                {"rank", r.rank},
                {"singular_values",
                 std::vector<double>(r.singular_values.data(),
                                     r.singular_values.data() + r.singular_values.size())}};
  }

  const sim::ArmModel& arm_;
  int n_;
  Regressor regressor_;
  VectorUpTo7d kp_, kd_;
  sim::DynamicsData dyn_nominal_;  // the arm without loads: analytic regressor and torques
  int link_ = -1;
  std::string link_name_;
  Vector10d own_;  // the link's own parameters, without loads
  estimate::IdentifiabilityReport analytic_id_;
  std::vector<std::vector<sim::Payload>> ref_payloads_;
  std::vector<std::string> ref_names_;
  Eigen::MatrixXd ref_params_;  // the compound link's ten parameters per reference (10 x m)
  std::vector<int> chosen_;     // estimated parameters (labeled, analytic)
  int p_ = 0;
  std::unique_ptr<estimate::ReferenceRegressor> ref_;
  std::unique_ptr<estimate::SqrtInformationLeastSquares> ls_;
  std::unique_ptr<estimate::ConsistentInertiaEstimator> consistent_;  // estimator: consistent
  Vector10d held_;      // the values of the parameters not estimated
  VectorUpTo7d sigma_;  // consistent: observation standard deviation per joint [N m]
  std::unique_ptr<ReferenceModels> models_;  // none for the analytic regressor
  estimate::ParamVector theta_;
  Eigen::VectorXd x_;
  estimate::ModelOutputs G_;
  estimate::RegressorEstimate Y_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, estimate::kMaxUpdateRows,
                estimate::kMaxLinearParams>
      Yp_;
  MatrixUpTo7x10d Y10_;
  VectorUpTo7d r_, tau_;
  std::unique_ptr<estimate::IdentifiabilityAccumulator> learned_acc_;
  int warnings_ = 0;
};

std::string CheckLoadEst(const json& params, Regressor regressor) {
  try {
    LoadEstParams::Parse(params, regressor);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return CheckReferenceModelLwpr(params);
}

harness::MethodInfo Info(const char* name, const char* description, Regressor regressor) {
  harness::MethodInfo info;
  info.name = name;
  info.description = description;
  info.params = LoadEstSpecs(regressor);
  info.check_all = [regressor](const json& p) { return CheckLoadEst(p, regressor); };
  info.make = [regressor](const harness::MethodContext& ctx) {
    return std::make_unique<LoadEstimationMethod>(ctx, LoadEstParams::Parse(ctx.params, regressor),
                                                  regressor);
  };
  return info;
}

}  // namespace

harness::MethodInfo LoadEstMethodInfo() {
  return Info("load-est",
              "the regressor of the compound last link from LWPR models learned under reference "
              "loads of known parameters (001 eq. 13); the load estimated online by least squares "
              "or RLS; tau = Y^(x_des) [1, pi^] + PD",
              Regressor::kLabeled);
}

harness::MethodInfo LoadEstUnlabeledMethodInfo() {
  return Info("load-est-unlabeled",
              "load-est from l + 1 reference models without their parameters (001 eq. 18): a "
              "transformed load is estimated and used for control",
              Regressor::kUnlabeled);
}

harness::MethodInfo AdaptiveAnalyticMethodInfo() {
  return Info("adaptive-analytic",
              "classic adaptive control on the arm's true analytic regressor of the compound link: "
              "tau = c + Y pi^ + PD with the same estimators (001 §II); a bound for load-est",
              Regressor::kAnalytic);
}

}  // namespace adb::methods
