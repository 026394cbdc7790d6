#pragma once

/// @file
/// The data side of the parametric inverse-dynamics model (paper 002 §III): from data recorded
/// under M conditions to the M x J weights and the J eigen-models' targets, robot-agnostic.
///
/// 1. Alignment (002 §III-B-1): the contents X_c are the inputs common to every condition. The
///    candidates are one reference condition's inputs; each finds its nearest neighbour in
///    every other condition (a k-d tree per condition, in inputs divided by a per-dimension
///    scale), and is kept when the farthest of those neighbours is within `max_distance`. The
///    aligned torques U_all (M x nC) hold, per condition, its outputs at the neighbour.
/// 2. Extraction (002 §III-B-2): U_all = Y Σ Vᵀ ≈ W F_basis, W the first J columns of Y
///    (M x J, row m: condition m's weights), F_basis the first J rows of Σ Vᵀ (J x nC: row j is
///    eigen-model j's n outputs at each content). J is given, or the smallest that keeps a
///    fraction of Σ σ². No centring: the weights carry the conditions' common part.
///
/// ```cpp
/// std::vector<ConditionData> data = ...;          // inputs d x T_m, outputs n x T_m
/// AlignedData aligned = AlignConditions(data, {scale, 0.1});
/// EigenModels eig = ExtractEigenModels(aligned.torques, {.explained = 0.9});
/// Eigen::MatrixXd targets = BasisTargets(eig, j, n);   // n x C: eigen-model j at the contents
/// ```

#include <Eigen/Core>
#include <limits>
#include <vector>

namespace adb::estimate {

/// What one condition recorded: inputs (d x T) and outputs (n x T), column t one sample.
struct ConditionData {
  Eigen::MatrixXd inputs;
  Eigen::MatrixXd outputs;
};

struct AlignmentOptions {
  /// Per-dimension divisor of the inputs (d, positive); empty: each input's standard deviation
  /// over all conditions' samples (1 where it is constant).
  Eigen::VectorXd scale;
  /// A candidate is kept when its nearest neighbour in every condition is at most this far
  /// (Euclidean, in scaled inputs).
  double max_distance = std::numeric_limits<double>::infinity();
  /// The condition whose inputs are the candidates.
  int reference = 0;
};

struct AlignedData {
  Eigen::MatrixXd contents;    // X_c: d x C, the reference condition's kept inputs
  Eigen::MatrixXd torques;     // U_all: M x nC, (m, c n + i) = output i of condition m at c
  Eigen::MatrixXi neighbours;  // M x C: the sample of condition m aligned with content c
  Eigen::VectorXd distance;    // C: the farthest neighbour's distance (scaled) per content
  Eigen::VectorXd scale;       // d: the scale used
  long candidates = 0;         // the reference condition's samples
};

/// Aligns the conditions' data (002 §III-B-1).
/// @throws std::invalid_argument when there are no conditions, a condition has no samples,
///         the sizes differ between conditions, a value is not finite, a scale is not positive,
///         the reference is out of range, or no candidate is within max_distance (the message
///         gives the smallest distance found).
AlignedData AlignConditions(const std::vector<ConditionData>& conditions,
                            const AlignmentOptions& options);

struct EigenModelOptions {
  /// J; 0: the smallest J with explained() >= `explained`.
  int dimensions = 0;
  /// The fraction of Σ σ² the J eigen-models keep, in (0, 1].
  double explained = 0.9;
};

struct EigenModels {
  Eigen::MatrixXd weights;          // W: M x J
  Eigen::MatrixXd basis;            // F_basis: J x nC
  Eigen::VectorXd singular_values;  // all of U_all's, descending
  double explained = 0.0;           // Σ_{j<J} σ_j² / Σ σ²
  int dimensions() const { return static_cast<int>(weights.cols()); }
};

/// The SVD factorisation of the aligned torques (002 §III-B-2).
/// @throws std::invalid_argument for an empty or non-finite matrix, J larger than the number of
///         conditions (or than nC), J < 0, a fraction outside (0, 1], or an all-zero matrix.
EigenModels ExtractEigenModels(const Eigen::MatrixXd& torques, const EigenModelOptions& options);

/// Eigen-model j's targets at the contents as an n x C matrix (row j of F_basis reshaped).
Eigen::MatrixXd BasisTargets(const EigenModels& models, int j, int n);

}  // namespace adb::estimate
