#include "estimate/labels.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>

#include "common/check.h"

namespace adb::estimate {

Eigen::MatrixXi ConfusionMatrix(const std::vector<int>& truth, const std::vector<int>& estimate,
                                int k_true, int k_est) {
  ADB_CHECK_SIZE(estimate.size(), truth.size());
  Eigen::MatrixXi c = Eigen::MatrixXi::Zero(std::max(0, k_true), std::max(0, k_est));
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] >= 0 && truth[i] < k_true && estimate[i] >= 0 && estimate[i] < k_est)
      ++c(truth[i], estimate[i]);
  }
  return c;
}

double Accuracy(const Eigen::MatrixXi& confusion) {
  const long total = confusion.sum();
  if (total == 0) return 0.0;
  const Eigen::Index n = std::min(confusion.rows(), confusion.cols());
  long diag = 0;
  for (Eigen::Index i = 0; i < n; ++i) diag += confusion(i, i);
  return static_cast<double>(diag) / static_cast<double>(total);
}

std::vector<int> BestMatching(const Eigen::MatrixXi& confusion) {
  const int kt = static_cast<int>(confusion.rows()), ke = static_cast<int>(confusion.cols());
  const int k = std::max(kt, ke);
  if (k > 9)
    throw std::invalid_argument("BestMatching: at most 9 labels, got " + std::to_string(k));
  // perm[e] = true label of estimate e over the padded k x k matrix
  std::vector<int> perm(static_cast<std::size_t>(k)), best;
  std::iota(perm.begin(), perm.end(), 0);
  long best_count = -1;
  do {
    long count = 0;
    for (int e = 0; e < ke; ++e) {
      if (perm[e] < kt) count += confusion(perm[e], e);
    }
    if (count > best_count) {
      best_count = count;
      best = perm;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  std::vector<int> out(static_cast<std::size_t>(ke), -1);
  for (int e = 0; e < ke; ++e) out[e] = best[e] < kt ? best[e] : -1;
  return out;
}

std::vector<int> Relabel(const std::vector<int>& estimate, const std::vector<int>& matching) {
  std::vector<int> out(estimate.size(), -1);
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const int e = estimate[i];
    if (e >= 0 && e < static_cast<int>(matching.size())) out[i] = matching[e];
  }
  return out;
}

}  // namespace adb::estimate
