#pragma once

/// @file
/// Comparing estimated context labels with the true ones: confusion matrices, accuracy and the
/// best matching of arbitrary cluster labels (EM separation) to the true labels.

#include <Eigen/Core>
#include <vector>

namespace adb::estimate {

/// Counts of (true, estimated) label pairs: rows are the true labels 0..k_true-1, columns the
/// estimated ones 0..k_est-1. Pairs with a label out of range (e.g. -1, "no estimate") are not
/// counted.
/// @throws std::exception if the sequences differ in length.
Eigen::MatrixXi ConfusionMatrix(const std::vector<int>& truth, const std::vector<int>& estimate,
                                int k_true, int k_est);

/// The share of counted pairs on the diagonal (0 when nothing is counted). Requires a square
/// matrix or uses the shorter side.
double Accuracy(const Eigen::MatrixXi& confusion);

/// The one-to-one map from estimated labels to true labels that maximises the matched count:
/// result[e] = the true label for estimate e (-1 when there are more estimated labels than true
/// ones and e stays unmatched). Exhaustive over permutations, so k = max(k_true, k_est) is
/// limited to 9.
/// @throws std::exception if k > 9.
std::vector<int> BestMatching(const Eigen::MatrixXi& confusion);

/// `estimate` relabelled through `matching` (labels out of range become -1).
std::vector<int> Relabel(const std::vector<int>& estimate, const std::vector<int>& matching);

}  // namespace adb::estimate
