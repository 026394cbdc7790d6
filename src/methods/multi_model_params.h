#pragma once

/// @file
/// The parameters of `multi-model` and `em-separation` (paper 000 §III), read once from the
/// validated JSON into typed structs: the methods hold enums, never the parameter strings.

#include <nlohmann/json.hpp>
#include <vector>

#include "harness/method.h"

namespace adb::methods {

/// Each context's model (`models`).
enum class ContextModels {
  kLwpr,  ///< "lwpr": learned
  kTrue,  ///< "true": the simulated arm's true inverse dynamics with the context's payloads
};

/// The context estimate over time (`temporal`).
enum class TemporalModel {
  kHmm,   ///< "hmm": forward filtering
  kNone,  ///< "none": the per-sample posterior
};

/// The observation variance of the likelihoods (`variance`).
enum class ObservationVariance {
  kLwpr,        ///< "lwpr": each model's own predictive confidence bound
  kLwprPooled,  ///< "lwpr_pooled": the bounds' mean square over the models covering the input
  kConstant,    ///< "constant": sigma
};

/// The feed-forward torque (`feedforward`).
enum class Feedforward {
  kArgmax,   ///< "argmax": the most probable context's model
  kMixture,  ///< "mixture": the posterior mixture of the models
};

/// em-separation's initial random responsibilities (`em_initial`).
enum class EmInitial {
  kPeriod,  ///< "period": a random context per trajectory period
  kSample,  ///< "sample": a random context per sample
};

/// The names of the enums' values in the parameters.
const harness::EnumNames<ContextModels>& ContextModelsNames();
const harness::EnumNames<TemporalModel>& TemporalModelNames();
const harness::EnumNames<ObservationVariance>& ObservationVarianceNames();
const harness::EnumNames<Feedforward>& FeedforwardNames();
const harness::EnumNames<EmInitial>& EmInitialNames();

/// The parameters both methods share.
struct MultiModelParams {
  ContextModels models = ContextModels::kLwpr;
  TemporalModel temporal = TemporalModel::kHmm;
  ObservationVariance variance = ObservationVariance::kLwpr;
  double sigma = 1.0;               ///< the constant observation standard deviation [N m]
  double stay_probability = 0.999;  ///< HMM: probability of staying in a context per step
  Feedforward feedforward = Feedforward::kArgmax;
  bool train_online = true;  ///< train the estimated context's model on each episode sample
  /// LWPR configuration overriding the inverse-dynamics defaults (methods/lwpr_id.h).
  nlohmann::json lwpr = nlohmann::json::object();

  /// The parameter specifications (names, defaults, checks).
  static std::vector<harness::ParamSpec> Specs();
  /// Reads parameters that passed the per-key checks (MethodRegistry::ValidateParams).
  /// @throws std::invalid_argument "<key>: <message>" for values that do not go together.
  static MultiModelParams Parse(const nlohmann::json& params);
  /// The parameters as Parse reads them.
  nlohmann::json ToJson() const;
};

/// em-separation's parameters: the shared ones and the EM's.
struct EmSeparationParams {
  MultiModelParams shared;
  int em_iterations = 6;       ///< EM iterations (M-step, then E-step)
  int collect_iterations = 6;  ///< trajectory periods of unlabeled data under the schedule
  int em_restarts = 1;         ///< EM runs from different random starts; the best is kept
  EmInitial em_initial = EmInitial::kPeriod;
  int em_coarse_iterations = 0;   ///< the first EM iterations train with wide fields
  double em_coarse_scale = 0.02;  ///< factor on init_D in the coarse iterations, in (0, 1]
  int m_step_epochs = 1;          ///< passes of each M-step over a model's samples

  /// The parameter specifications: MultiModelParams::Specs() and the EM's.
  static std::vector<harness::ParamSpec> Specs();
  /// As MultiModelParams::Parse.
  static EmSeparationParams Parse(const nlohmann::json& params);
  /// The parameters as Parse reads them.
  nlohmann::json ToJson() const;
};

}  // namespace adb::methods
