#pragma once

/// @file
/// A discrete hidden Markov model over K contexts, in log space: the online forward filter,
/// forward-backward smoothing and Viterbi alignment over a recorded matrix of observation
/// log-likelihoods (paper 000 §III-A). The model (HmmModel) is built once, validated and
/// const; the filter's state (HmmBelief) holds the normalised log posterior and its scratch.
///
/// Conventions: transition(i, j) = P(c_{t+1} = j | c_t = i); the prior is the distribution of
/// the first context before its observation; log_lik(i, t) = log p(o_t | c_t = i), a K x T
/// matrix (one column per observation). A log-likelihood of -inf rules a context out for that
/// step; a column that rules out every context (or holds a NaN) carries no information and is
/// skipped (the belief only moves by the transition).

#include <Eigen/Core>
#include <vector>

namespace adb::estimate {

/// A validated HMM: K contexts, transition matrix and prior, kept as logs.
struct HmmModel {
  int k = 0;                       // number of contexts
  Eigen::MatrixXd log_transition;  // log P(c_{t+1} = j | c_t = i) (k x k)
  Eigen::VectorXd log_prior;       // log P(c_0 = i) (k)
};

/// An HMM that stays in its context with probability `stay_probability` each step and moves to
/// each other context with (1 - stay) / (k - 1); uniform prior. For k = 1 the stay probability
/// is ignored (the transition is 1).
/// @throws std::exception (std::invalid_argument) naming `K` if k < 1 or
///         `stay_probability` if it is not in [0, 1].
HmmModel MakeStayHmm(int k, double stay_probability = 0.999);

/// An HMM from an explicit transition matrix (rows sum to 1) and prior (sums to 1).
/// @throws std::exception (std::invalid_argument) naming `transition[i][j]` or `prior[i]` for
///         an entry outside [0, 1], a row or the prior not summing to 1 (within 1e-9), or sizes
///         that differ; `K` for an empty matrix.
HmmModel MakeHmm(const Eigen::MatrixXd& transition, const Eigen::VectorXd& prior);

/// The online forward filter's state: the normalised log posterior over contexts after the
/// observations so far. Sized once from the model; FilterStep does not allocate.
class HmmBelief {
 public:
  explicit HmmBelief(const HmmModel& model);

  /// Back to the state before the first observation.
  void Reset(const HmmModel& model);

  /// log P(c_t = i | o_0..o_t) after the last step (k); the prior before the first.
  const Eigen::VectorXd& log_posterior() const { return log_post_; }
  /// The most probable context (the lowest index among ties).
  int argmax() const;
  /// Sum over the steps of log p(o_t | o_0..o_{t-1}): the log evidence of the observations.
  double log_evidence() const { return log_evidence_; }
  /// Steps so far (skipped uninformative ones included).
  long steps() const { return steps_; }
  /// Steps whose log-likelihoods ruled out every context or were NaN.
  long skipped() const { return skipped_; }

 private:
  friend void FilterStep(const HmmModel&, HmmBelief*, const Eigen::Ref<const Eigen::VectorXd>&);
  Eigen::VectorXd log_post_, scratch_;
  double log_evidence_ = 0.0;
  long steps_ = 0, skipped_ = 0;
};

/// One forward step: predicts with the transition (from the prior at the first step), weighs
/// with the likelihoods and normalises. Allocation-free.
/// @param log_lik  log p(o_t | c_t = i) (k)
/// @throws std::exception if sizes differ.
void FilterStep(const HmmModel& model, HmmBelief* belief,
                const Eigen::Ref<const Eigen::VectorXd>& log_lik);

/// One step without a temporal model: the posterior is the likelihood times a fixed prior,
/// normalised (paper 000 eq. 5). Writes the log posterior into `log_post` (k); an
/// uninformative column gives the prior. Allocation-free.
void StaticPosterior(const Eigen::Ref<const Eigen::VectorXd>& log_prior,
                     const Eigen::Ref<const Eigen::VectorXd>& log_lik,
                     Eigen::Ref<Eigen::VectorXd> log_post);

/// Forward-backward smoothing over a whole record: writes log P(c_t = i | o_0..o_{T-1}) into
/// `log_post` (resized to k x T) and returns the log evidence.
/// @throws std::exception if log_lik does not have k rows.
double Smooth(const HmmModel& model, const Eigen::MatrixXd& log_lik, Eigen::MatrixXd* log_post);

/// The most probable context sequence (Viterbi) over a whole record; writes its log joint
/// probability into `log_prob` if given. Ties go to the lowest index.
/// @throws std::exception if log_lik does not have k rows.
std::vector<int> Viterbi(const HmmModel& model, const Eigen::MatrixXd& log_lik,
                         double* log_prob = nullptr);

/// Per column, the index of the largest entry (lowest among ties).
std::vector<int> ColumnArgmax(const Eigen::MatrixXd& m);

/// log(sum(exp(v))) computed stably; -inf for an all -inf vector.
double LogSumExp(const Eigen::Ref<const Eigen::VectorXd>& v);

}  // namespace adb::estimate
