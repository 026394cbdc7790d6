#include "estimate/hmm.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "common/check.h"

namespace adb::estimate {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

std::string Num(double v) {
  std::string s = std::to_string(v);
  return s;
}

double SafeLog(double p) { return p > 0.0 ? std::log(p) : kNegInf; }

// out(j) = log sum_i exp(log_prev(i) + log_transition(i, j)); allocation-free
void Predict(const HmmModel& model, const Eigen::Ref<const Eigen::VectorXd>& log_prev,
             Eigen::Ref<Eigen::VectorXd> out) {
  for (int j = 0; j < model.k; ++j) {
    double m = kNegInf;
    for (int i = 0; i < model.k; ++i) m = std::max(m, log_prev[i] + model.log_transition(i, j));
    if (!std::isfinite(m)) {
      out[j] = kNegInf;
      continue;
    }
    double s = 0.0;
    for (int i = 0; i < model.k; ++i) s += std::exp(log_prev[i] + model.log_transition(i, j) - m);
    out[j] = m + std::log(s);
  }
}

// v - LogSumExp(v) in place; returns the normaliser (non-finite when v carries no mass)
double NormaliseInPlace(Eigen::Ref<Eigen::VectorXd> v) {
  const double z = LogSumExp(v);
  if (std::isfinite(z)) v.array() -= z;
  return z;
}

}  // namespace

double LogSumExp(const Eigen::Ref<const Eigen::VectorXd>& v) {
  double m = kNegInf;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (std::isnan(v[i])) return std::numeric_limits<double>::quiet_NaN();
    m = std::max(m, v[i]);
  }
  if (!std::isfinite(m)) return m;
  double s = 0.0;
  for (Eigen::Index i = 0; i < v.size(); ++i) s += std::exp(v[i] - m);
  return m + std::log(s);
}

HmmModel MakeStayHmm(int k, double stay_probability) {
  if (k < 1) throw std::invalid_argument("K: must be at least 1, got " + std::to_string(k));
  if (!(stay_probability >= 0.0 && stay_probability <= 1.0)) {
    throw std::invalid_argument("stay_probability: must be in [0, 1], got " +
                                Num(stay_probability));
  }
  Eigen::MatrixXd t(k, k);
  if (k == 1) {
    t(0, 0) = 1.0;
  } else {
    t.setConstant((1.0 - stay_probability) / (k - 1));
    t.diagonal().setConstant(stay_probability);
  }
  return MakeHmm(t, Eigen::VectorXd::Constant(k, 1.0 / k));
}

HmmModel MakeHmm(const Eigen::MatrixXd& transition, const Eigen::VectorXd& prior) {
  const int k = static_cast<int>(transition.rows());
  if (k < 1) throw std::invalid_argument("K: the transition matrix is empty");
  if (transition.cols() != k) {
    throw std::invalid_argument("transition: must be square, got " + std::to_string(k) + " x " +
                                std::to_string(transition.cols()));
  }
  if (prior.size() != k) {
    throw std::invalid_argument("prior: must have " + std::to_string(k) + " entries, got " +
                                std::to_string(prior.size()));
  }
  // entries are probabilities, rows and the prior distributions
  for (int i = 0; i < k; ++i) {
    double row = 0.0;
    for (int j = 0; j < k; ++j) {
      const double p = transition(i, j);
      if (!(p >= 0.0 && p <= 1.0)) {
        throw std::invalid_argument("transition[" + std::to_string(i) + "][" + std::to_string(j) +
                                    "]: must be in [0, 1], got " + Num(p));
      }
      row += p;
    }
    if (std::abs(row - 1.0) > 1e-9) {
      throw std::invalid_argument("transition[" + std::to_string(i) + "]: must sum to 1, got " +
                                  Num(row));
    }
  }
  double sum = 0.0;
  for (int i = 0; i < k; ++i) {
    if (!(prior[i] >= 0.0 && prior[i] <= 1.0)) {
      throw std::invalid_argument("prior[" + std::to_string(i) + "]: must be in [0, 1], got " +
                                  Num(prior[i]));
    }
    sum += prior[i];
  }
  if (std::abs(sum - 1.0) > 1e-9)
    throw std::invalid_argument("prior: must sum to 1, got " + Num(sum));
  HmmModel m;
  m.k = k;
  m.log_transition = transition.unaryExpr([](double p) { return SafeLog(p); });
  m.log_prior = prior.unaryExpr([](double p) { return SafeLog(p); });
  return m;
}

HmmBelief::HmmBelief(const HmmModel& model) : log_post_(model.k), scratch_(model.k) {
  Reset(model);
}

void HmmBelief::Reset(const HmmModel& model) {
  ADB_CHECK_SIZE(log_post_.size(), model.k);
  log_post_ = model.log_prior;
  log_evidence_ = 0.0;
  steps_ = 0;
  skipped_ = 0;
}

int HmmBelief::argmax() const {
  int best = 0;
  for (int i = 1; i < log_post_.size(); ++i) {
    if (log_post_[i] > log_post_[best]) best = i;
  }
  return best;
}

void FilterStep(const HmmModel& model, HmmBelief* b,
                const Eigen::Ref<const Eigen::VectorXd>& log_lik) {
  ADB_CHECK_SIZE(log_lik.size(), model.k);
  ADB_CHECK_SIZE(b->log_post_.size(), model.k);
  // predict: the prior at the first step, the transition afterwards
  if (b->steps_ == 0) {
    b->scratch_ = model.log_prior;
  } else {
    Predict(model, b->log_post_, b->scratch_);
  }
  ++b->steps_;
  // weigh and normalise; an uninformative observation leaves the prediction
  b->log_post_ = b->scratch_ + log_lik;
  const double z = NormaliseInPlace(b->log_post_);
  if (!std::isfinite(z)) {
    b->log_post_ = b->scratch_;
    ++b->skipped_;
    return;
  }
  b->log_evidence_ += z;
}

void StaticPosterior(const Eigen::Ref<const Eigen::VectorXd>& log_prior,
                     const Eigen::Ref<const Eigen::VectorXd>& log_lik,
                     Eigen::Ref<Eigen::VectorXd> log_post) {
  ADB_CHECK_SIZE(log_lik.size(), log_prior.size());
  ADB_CHECK_SIZE(log_post.size(), log_prior.size());
  log_post = log_prior + log_lik;
  if (!std::isfinite(NormaliseInPlace(log_post))) log_post = log_prior;
}

double Smooth(const HmmModel& model, const Eigen::MatrixXd& log_lik, Eigen::MatrixXd* log_post) {
  ADB_CHECK_SIZE(log_lik.rows(), model.k);
  const Eigen::Index n = log_lik.cols();
  const int k = model.k;
  log_post->resize(k, n);
  if (n == 0) return 0.0;
  // forward: normalised alpha, with the effective (possibly skipped) likelihood columns kept
  Eigen::MatrixXd& alpha = *log_post;
  Eigen::MatrixXd eff(k, n);
  Eigen::VectorXd pred(k), col(k);
  double evidence = 0.0;
  for (Eigen::Index t = 0; t < n; ++t) {
    if (t == 0) {
      pred = model.log_prior;
    } else {
      Predict(model, alpha.col(t - 1), pred);
    }
    col = pred + log_lik.col(t);
    const double z = LogSumExp(col);
    if (std::isfinite(z)) {
      eff.col(t) = log_lik.col(t);
      alpha.col(t) = col.array() - z;
      evidence += z;
    } else {
      eff.col(t).setZero();
      alpha.col(t) = pred;
    }
  }
  // backward: beta_t(i) = log sum_j T(i, j) p(o_{t+1} | j) beta_{t+1}(j), normalised per step
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(k), next(k);
  for (Eigen::Index t = n - 1; t >= 0; --t) {
    // posterior of step t
    col = alpha.col(t) + beta;
    NormaliseInPlace(col);
    alpha.col(t) = col;
    if (t == 0) break;
    next = eff.col(t) + beta;
    for (int i = 0; i < k; ++i) {
      double m = kNegInf;
      for (int j = 0; j < k; ++j) m = std::max(m, model.log_transition(i, j) + next[j]);
      if (!std::isfinite(m)) {
        col[i] = kNegInf;
        continue;
      }
      double s = 0.0;
      for (int j = 0; j < k; ++j) s += std::exp(model.log_transition(i, j) + next[j] - m);
      col[i] = m + std::log(s);
    }
    NormaliseInPlace(col);
    beta = col;
  }
  return evidence;
}

std::vector<int> Viterbi(const HmmModel& model, const Eigen::MatrixXd& log_lik, double* log_prob) {
  ADB_CHECK_SIZE(log_lik.rows(), model.k);
  const Eigen::Index n = log_lik.cols();
  const int k = model.k;
  std::vector<int> path(static_cast<std::size_t>(n), 0);
  if (n == 0) {
    if (log_prob != nullptr) *log_prob = 0.0;
    return path;
  }
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic> back(k, n);
  Eigen::VectorXd delta(k), pred(k), col(k);
  double offset = 0.0;  // the max subtracted each step, so delta stays near 0
  for (Eigen::Index t = 0; t < n; ++t) {
    // best predecessor of each context
    if (t == 0) {
      pred = model.log_prior;
      back.col(0).setZero();
    } else {
      for (int j = 0; j < k; ++j) {
        int arg = 0;
        double best = delta[0] + model.log_transition(0, j);
        for (int i = 1; i < k; ++i) {
          const double v = delta[i] + model.log_transition(i, j);
          if (v > best) {
            best = v;
            arg = i;
          }
        }
        pred[j] = best;
        back(j, t) = arg;
      }
    }
    // weigh; an uninformative column leaves the prediction
    col = pred + log_lik.col(t);
    double m = kNegInf;
    bool nan = false;
    for (int j = 0; j < k; ++j) {
      nan |= std::isnan(col[j]);
      m = std::max(m, col[j]);
    }
    if (nan || !std::isfinite(m)) {
      col = pred;
      m = col.maxCoeff();
    }
    delta = col.array() - m;
    offset += m;
  }
  // backtrack from the best final context
  int best = 0;
  for (int j = 1; j < k; ++j) {
    if (delta[j] > delta[best]) best = j;
  }
  if (log_prob != nullptr) *log_prob = offset + delta[best];
  for (Eigen::Index t = n - 1; t >= 0; --t) {
    path[static_cast<std::size_t>(t)] = best;
    best = back(best, t);
  }
  return path;
}

std::vector<int> ColumnArgmax(const Eigen::MatrixXd& m) {
  std::vector<int> out(static_cast<std::size_t>(m.cols()), 0);
  for (Eigen::Index t = 0; t < m.cols(); ++t) {
    int best = 0;
    for (int i = 1; i < m.rows(); ++i) {
      if (m(i, t) > m(best, t)) best = i;
    }
    out[static_cast<std::size_t>(t)] = best;
  }
  return out;
}

}  // namespace adb::estimate
