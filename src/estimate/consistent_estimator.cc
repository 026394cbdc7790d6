#include "estimate/consistent_estimator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace adb::estimate {

ConsistentInertiaEstimator::ConsistentInertiaEstimator(const InertialVector& prior_mean,
                                                       const LogCholeskyVector& prior_std,
                                                       const ConsistentEstimatorOptions& options)
    : options_(options), llt_(kMaxRows) {
  if (!LogCholeskyFromParams(prior_mean, &theta0_)) {
    throw std::invalid_argument(
        "consistent estimator: the prior body is not physically consistent (its pseudo-inertia "
        "is not positive definite)");
  }
  if (!prior_std.allFinite() || !(prior_std.array() > 0.0).all()) {
    throw std::invalid_argument(
        "consistent estimator: every prior standard deviation must be positive and finite");
  }
  if (!(options.process_std >= 0.0 && options.process_std < 1.0)) {
    throw std::invalid_argument("consistent estimator: process_std must be in [0, 1), got " +
                                std::to_string(options.process_std));
  }
  if (options.iterations < 1) {
    throw std::invalid_argument("consistent estimator: iterations must be at least 1, got " +
                                std::to_string(options.iterations));
  }
  if (!(options.max_step > 0.0) || !std::isfinite(options.max_step)) {
    throw std::invalid_argument("consistent estimator: max_step must be positive, got " +
                                std::to_string(options.max_step));
  }
  if (!(options.noise_memory >= 0.0) || !std::isfinite(options.noise_memory)) {
    throw std::invalid_argument("consistent estimator: noise_memory must be >= 0, got " +
                                std::to_string(options.noise_memory));
  }
  if (!(options.prior_pull >= 0.0 && options.prior_pull < 1.0)) {
    throw std::invalid_argument("consistent estimator: prior_pull must be in [0, 1), got " +
                                std::to_string(options.prior_pull));
  }
  P0_ = prior_std.array().square().matrix().asDiagonal();
  a_ = std::sqrt(1.0 - options.process_std * options.process_std);
  Reset();
}

void ConsistentInertiaEstimator::Pin(int k, double value, double std) {
  if (k < 0 || k >= 10 || !(std > 0.0) || !std::isfinite(std) || !std::isfinite(value)) {
    throw std::invalid_argument(
        "consistent estimator: a pin needs a parameter in 0..9 and a "
        "positive standard deviation");
  }
  for (int i = 0; i < n_pins_; ++i) {
    if (pin_k_[i] == k) {
      pin_value_[i] = value;
      pin_std_[i] = std;
      return;
    }
  }
  pin_k_[n_pins_] = k;
  pin_value_[n_pins_] = value;
  pin_std_[n_pins_] = std;
  ++n_pins_;
}

void ConsistentInertiaEstimator::Reset() {
  theta_ = theta0_;
  P_ = P0_;
  pi_ = ParamsFromLogCholesky(theta_);
  nu2_.setZero();
  updates_ = skipped_ = 0;
}

void ConsistentInertiaEstimator::Update(const Eigen::Ref<const Eigen::MatrixXd>& Y,
                                        const Eigen::Ref<const Eigen::VectorXd>& r,
                                        const Eigen::Ref<const Eigen::VectorXd>& sigma) {
  ++updates_;
  // the transition: a random walk whose covariance relaxes toward the prior's
  if (options_.prior_pull > 0.0) theta_ += options_.prior_pull * (theta0_ - theta_);
  P_ = (a_ * a_) * P_ + (1.0 - a_ * a_) * P0_;
  // the rows to use: the finite data rows, then the pins
  int m = 0;
  const int rows = static_cast<int>(std::min<Eigen::Index>(Y.rows(), kMaxUpdateRows));
  Yv_.resize(rows + n_pins_, 10);
  r_.resize(rows + n_pins_);
  sigma_.resize(rows + n_pins_);
  for (int i = 0; i < rows; ++i) {
    if (!Y.row(i).allFinite() || !std::isfinite(r[i]) || !(sigma[i] > 0.0) ||
        !std::isfinite(sigma[i])) {
      ++skipped_;
      continue;
    }
    Yv_.row(m) = Y.row(i);
    r_[m] = r[i];
    sigma_[m] = sigma[i];
    if (options_.noise_memory > 0.0) {
      // the innovation at the prediction: its running mean square floors the variance
      const double nu = r[i] - Y.row(i).dot(pi_);
      const double w = std::max(1.0 / options_.noise_memory, 1.0 / static_cast<double>(updates_));
      nu2_[i] += w * (nu * nu - nu2_[i]);
      sigma_[m] = std::max(sigma[i], std::sqrt(nu2_[i]));
    }
    ++m;
  }
  const int data_rows = m;
  for (int i = 0; i < n_pins_; ++i) {
    Yv_.row(m).setZero();
    Yv_(m, pin_k_[i]) = 1.0;
    r_[m] = pin_value_[i];
    sigma_[m] = pin_std_[i];
    ++m;
  }
  if (data_rows == 0) {
    pi_ = ParamsFromLogCholesky(theta_);
    return;
  }
  Yv_.conservativeResize(m, 10);
  r_.conservativeResize(m);
  sigma_.conservativeResize(m);
  H_.resize(m, 10);
  nu_.resize(m);
  S_.resize(m, m);
  PHt_.resize(10, m);
  K_.resize(10, m);
  Kt_.resize(m, 10);
  // Gauss-Newton: linearise at theta_i, step from the prediction
  theta_pred_ = theta_;
  for (int it = 0; it < options_.iterations; ++it) {
    ParamsFromLogCholesky(theta_, &pi_, &dpi_);
    H_.noalias() = Yv_ * dpi_;
    step_ = theta_pred_ - theta_;
    nu_ = r_;
    nu_.noalias() -= Yv_ * pi_;
    nu_.noalias() -= H_ * step_;
    PHt_.noalias() = P_ * H_.transpose();
    S_.noalias() = H_ * PHt_;
    S_.diagonal() += sigma_.array().square().matrix();
    llt_.compute(S_);
    if (llt_.info() != Eigen::Success) {
      theta_ = theta_pred_;
      ++skipped_;
      pi_ = ParamsFromLogCholesky(theta_);
      return;
    }
    // K = P H^T S^-1, solved: S K^T = H P
    Kt_ = PHt_.transpose();
    llt_.solveInPlace(Kt_);
    K_ = Kt_.transpose();
    step_.noalias() = K_ * nu_;
    const double largest = step_.cwiseAbs().maxCoeff();
    if (!std::isfinite(largest)) {
      theta_ = theta_pred_;
      ++skipped_;
      pi_ = ParamsFromLogCholesky(theta_);
      return;
    }
    if (largest > options_.max_step) step_ *= options_.max_step / largest;
    theta_ = theta_pred_ + step_;
  }
  // Joseph form with the last linearisation: P = (I - K H) P (I - K H)^T + K R K^T
  A_.setIdentity();
  A_.noalias() -= K_ * H_;
  Eigen::Matrix<double, 10, 10> AP;
  AP.noalias() = A_ * P_;
  P_.noalias() = AP * A_.transpose();
  PHt_ = K_ * sigma_.array().square().matrix().asDiagonal();
  P_.noalias() += PHt_ * K_.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  pi_ = ParamsFromLogCholesky(theta_);
}

}  // namespace adb::estimate
