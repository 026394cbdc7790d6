#pragma once

/// @file
/// LWPR's generic code path, for tests. Update and Predict compile the per-field work with the
/// common input dimensions (1, 2, 3, 9, 21), projection counts (1 to 3) and diag_only as
/// constants; the functions here run the same computation with every size a run-time value,
/// the code that all other sizes use. Both must give the same model, bit for bit.

#include <Eigen/Core>

#include "learn/lwpr_config.h"
#include "learn/lwpr_model.h"
#include "learn/lwpr_workspace.h"

namespace adb::learn::internal {

/// Update (learn/lwpr.h) without the compile-time specialisations.
bool UpdateGeneric(const LwprConfig& config, LwprModel* model, LwprWorkspace* ws,
                   const Eigen::Ref<const Eigen::VectorXd>& x,
                   const Eigen::Ref<const Eigen::VectorXd>& y);

/// Predict with confidence bounds (learn/lwpr.h) without the compile-time specialisations.
void PredictGeneric(const LwprModel& model, LwprWorkspace* ws,
                    const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y,
                    Eigen::Ref<Eigen::VectorXd> conf);

}  // namespace adb::learn::internal
