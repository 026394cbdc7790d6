#pragma once

/// @file
/// A set of inverse models of the arm, one per reference load, as the methods built on learned
/// models of known loads use them (paper 001's reference models, paper 000 §IV's labeled
/// contexts): learned by LWPR in one training phase per load — online, under composite control
/// with the model being learned after some PD periods (the papers' protocol), or after the
/// phase under PD throughout — or the arm's true dynamics under each load (`models: true`).
/// Every other sample of a phase trains; the others of its last period measure the model's own
/// nMSE.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/eigen_types.h"
#include "estimate/reference_regressor.h"
#include "harness/method.h"
#include "learn/lwpr.h"
#include "sim/dynamics.h"

namespace adb::methods {

/// How the reference models are made.
struct ReferenceModelSettings {
  bool true_models = false;     // the arm's true dynamics under each load
  nlohmann::json lwpr;          // LWPR configuration overrides (methods/lwpr_id.h)
  int training_iterations = 0;  // periods per load; 0: the episode's
  bool online = true;           // learn during the phase, composite control after PD
  int pd_iterations = 3;        // PD periods at the start of an online phase
};

/// The part of a check_all (harness::MethodInfo) that methods built on reference models share:
/// "" or the message of the `lwpr` overrides, unless the parameters take the true models
/// (`models: "true"`) or have no learner.
std::string CheckReferenceModelLwpr(const nlohmann::json& params);

class ReferenceModels {
 public:
  /// One model per entry of `loads` (each a payload set), named by `names`.
  ReferenceModels(const harness::MethodContext& ctx, std::vector<std::vector<sim::Payload>> loads,
                  std::vector<std::string> names, const ReferenceModelSettings& settings);

  int size() const { return static_cast<int>(loads_.size()); }
  const std::vector<std::vector<sim::Payload>>& loads() const { return loads_; }
  const std::vector<std::string>& names() const { return names_; }

  /// The phases to request: one per load (none for the true models).
  std::vector<harness::TrainingRequest> TrainingPhases() const;
  /// Offline learning from the recorded phases (nothing when the phases are online).
  void Train(const std::vector<harness::TrainingSet>& sets);
  /// Online learning: the sample of phase `phase`.
  void ObserveTraining(int phase, const harness::Sample& s);
  /// In an online phase (in.training_phase): the feed-forward of that phase's model at the
  /// desired state into `tau_ff` (zero under PD or outside the model's data). Returns false
  /// when `in` is not in a phase of these models. Allocation-free.
  bool PhaseFeedforward(const harness::ControlInput& in, VectorUpTo7d* tau_ff);

  /// Every model at x = (q, qd, qdd): the torques into the columns of `G` (nq x size()), and,
  /// when `conf` is given, each learned model's confidence bound (+inf where no field is
  /// active; 0 for the true models). Allocation-free.
  void Predict(const Eigen::Ref<const Eigen::VectorXd>& x, estimate::ModelOutputs* G,
               estimate::ModelOutputs* conf = nullptr);

  /// LWPR updates the models rejected (non-finite inputs).
  int rejected() const;
  /// Per model: {"name", "updates", "fields", "nmse"} (learned), {"name"} (true).
  nlohmann::json Diagnostics() const;
  /// The training data of the phases and the models' size (MethodCosts; the true models are
  /// privileged and learned from nothing).
  harness::MethodCosts Costs() const;

 private:
  void Learn(int i, const harness::Sample& s);

  const sim::ArmModel& arm_;
  int n_;
  std::vector<std::vector<sim::Payload>> loads_;
  std::vector<std::string> names_;
  ReferenceModelSettings settings_;
  long period_steps_;
  double dt_;
  learn::LwprConfig config_;
  std::vector<learn::LwprModel> models_;
  std::vector<learn::LwprWorkspace> ws_;
  std::vector<std::unique_ptr<sim::DynamicsData>> dyn_;  // true models
  Eigen::VectorXd x_;
  VectorUpTo7d tau_, conf_;
  // each model's held-out error on its own phase's last period
  std::vector<Eigen::VectorXd> err_, sum_, sum2_;
  std::vector<long> count_, seen_;
};

}  // namespace adb::methods
