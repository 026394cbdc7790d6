#pragma once

/// @file
/// The true values of the continuous quantities a method estimates (method.h,
/// EstimatedQuantity), from the payloads the load schedule currently mounts: the payload mass,
/// and the inertial parameters of a link with its payloads (sim::LinkInertialParameters, the
/// convention of the link regressor). Resolved once against the robot; computed per step
/// without allocating.

#include <vector>

#include "common/eigen_types.h"
#include "harness/method.h"
#include "sim/arm_model.h"
#include "sim/payload.h"

namespace adb::harness {

/// A method's declared estimates resolved against one robot: where each value's truth comes
/// from. Immutable after construction.
class EstimateTruth {
 public:
  /// Checks `quantities` (unique names, sizes, kinds) and resolves the link of every
  /// kLoadParam quantity on `arm`.
  /// @throws std::exception naming the quantity if a name repeats, a size or parameter index
  ///         is invalid, a kLoadParam name is not "load.<link>.<param>" of its link and param,
  ///         or its link is not a moving link of `arm`.
  EstimateTruth(const sim::ArmModel& arm, std::vector<EstimatedQuantity> quantities);

  const std::vector<EstimatedQuantity>& quantities() const { return quantities_; }
  /// The number of flattened values (EstimateSize of the quantities).
  int size() const { return size_; }
  /// Whether value `i` of the flattened vector has a truth (false for kVector quantities).
  bool has_truth(int i) const { return source_[i].kind != EstimateKind::kVector; }

  /// The truth of every flattened value for the mounted `payloads`, into `truth` (size());
  /// NaN for values without truth. Allocation-free.
  void Compute(const std::vector<sim::Payload>& payloads, Eigen::Ref<Eigen::VectorXd> truth) const;

 private:
  struct Source {
    EstimateKind kind = EstimateKind::kVector;
    int link = -1;   // kLoadParam: moving link index
    int param = -1;  // kLoadParam: parameter index
  };
  const sim::ArmModel* arm_;
  std::vector<EstimatedQuantity> quantities_;
  std::vector<Source> source_;  // one per flattened value (size_)
  int size_ = 0;
};

}  // namespace adb::harness
