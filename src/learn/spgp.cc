#include "learn/spgp.h"

#include <LBFGS.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "common/check.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "common/rng.h"

namespace adb::learn {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using nlohmann::json;

constexpr double kLog2Pi = 1.8378770664093454836;  // log(2π)

std::string Num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

// ---------------------------------------------------------------------------------------------
// the FITC likelihood (Snelson & Ghahramani 2006), Cholesky-based
//
// With L Lᵀ = Kmm + jitter σ_f² I, V = L⁻¹ Kmn, Q = Vᵀ V, Λ = diag(σ_f² − diag Q) + σ_n² I and
// A = I + V Λ⁻¹ Vᵀ = LA LAᵀ, the covariance of y is C = Q + Λ, with
//   C⁻¹ = Λ⁻¹ − Λ⁻¹ Rᵀ R Λ⁻¹ (R = LA⁻¹ V),  log|C| = log|Λ| + log|A|.
// The gradient: with W = C⁻¹ − a aᵀ (a = C⁻¹ y) and W̃ = W minus its diagonal,
//   ∂F/∂Kmn = U W̃,  ∂F/∂Kmm = −½ U W̃ Uᵀ  (U = Kmm⁻¹ Kmn = L⁻ᵀ V),  ∂F/∂σ_n² = ½ tr W,
// ∂F/∂k(x_i, x_i) = ½ W_ii, and V W̃ = A⁻¹ V Λ⁻¹ − (V a) aᵀ − V diag(W), so nothing N x N is
// ever formed: every step is O(M² N).

// what one evaluation produces
struct Fitc {
  double nlml = 0.0;    // −log p(y | x, h)
  VectorXd alpha;       // L⁻ᵀ V a, the predictive mean's weights (with `prediction`)
  MatrixXd chol_kmm;    // L (with `prediction`)
  MatrixXd chol_a;      // LA (with `prediction`)
  std::string failure;  // why the evaluation failed (empty on success)
};

// k(a_i, b_j) = sf2 exp(−½ |a_i − b_j|²) for the columns of pre-scaled inputs
void CrossKernel(const MatrixXd& a, const MatrixXd& b, double sf2, MatrixXd* k) {
  k->resize(a.cols(), b.cols());
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    for (Eigen::Index i = 0; i < a.cols(); ++i) {
      (*k)(i, j) = sf2 * std::exp(-0.5 * (a.col(i) - b.col(j)).squaredNorm());
    }
  }
}

// evaluates FITC at h on (x, y); false (with e->failure) if a factorisation fails or a value is
// not finite. Writes the gradient when `grad` is not null and the prediction terms on request.
bool EvaluateFitc(const SpgpHyperparameters& h, const Eigen::Ref<const MatrixXd>& x,
                  const Eigen::Ref<const VectorXd>& y, double jitter, bool prediction, Fitc* e,
                  SpgpHyperparameters* grad) {
  const Eigen::Index n = x.cols();
  const Eigen::Index m = h.pseudo_inputs.cols();
  const double sf2 = std::exp(h.log_signal_variance);
  const double sn2 = std::exp(h.log_noise_variance);
  const VectorXd inv_ell = (-h.log_length_scale.array()).exp().matrix();
  const auto fail = [&](const std::string& why) {
    e->failure = why;
    return false;
  };
  // hyperparameters a factorisation can work with
  if (!(sf2 > 0.0) || !std::isfinite(sf2) || !(sn2 > 0.0) || !std::isfinite(sn2) ||
      !inv_ell.allFinite() || !(inv_ell.array() > 0.0).all() || !h.pseudo_inputs.allFinite()) {
    return fail("the hyperparameters are out of range (a variance or length scale is 0 or inf)");
  }
  // kernel matrices over inputs scaled by the length scales
  const MatrixXd xs = inv_ell.asDiagonal() * x;
  const MatrixXd xbs = inv_ell.asDiagonal() * h.pseudo_inputs;
  MatrixXd kmm, kmn;
  CrossKernel(xbs, xbs, sf2, &kmm);
  kmm.diagonal().array() += jitter * sf2;
  CrossKernel(xbs, xs, sf2, &kmn);
  // Kmm + jitter = L Lᵀ
  const Eigen::LLT<MatrixXd> llt_kmm(kmm);
  if (llt_kmm.info() != Eigen::Success || !llt_kmm.matrixLLT().allFinite()) {
    return fail("Kmm + jitter sigma_f^2 I is not positive definite (jitter = " + Num(jitter) + ")");
  }
  // V = L⁻¹ Kmn and the FITC diagonal Λ = σ_f² − diag(VᵀV) + σ_n²
  MatrixXd v = kmn;
  llt_kmm.matrixL().solveInPlace(v);
  const VectorXd lambda = ((sf2 + sn2) - v.colwise().squaredNorm().transpose().array()).matrix();
  if (!lambda.allFinite() || !(lambda.array() > 0.0).all()) {
    return fail("the FITC diagonal Lambda is not positive");
  }
  const VectorXd inv_lambda = lambda.cwiseInverse();
  // A = I + V Λ⁻¹ Vᵀ = LA LAᵀ
  const MatrixXd vs = v * inv_lambda.cwiseSqrt().asDiagonal();
  MatrixXd a_mat = MatrixXd::Identity(m, m);
  a_mat.selfadjointView<Eigen::Lower>().rankUpdate(vs);
  const Eigen::LLT<MatrixXd> llt_a(a_mat);
  if (llt_a.info() != Eigen::Success || !llt_a.matrixLLT().allFinite()) {
    return fail("I + V Lambda^-1 V^T is not positive definite");
  }
  // R = LA⁻¹ V, β = R Λ⁻¹ y, a = C⁻¹ y = Λ⁻¹ (y − Rᵀ β)
  MatrixXd r = v;
  llt_a.matrixL().solveInPlace(r);
  const VectorXd beta = r * y.cwiseProduct(inv_lambda);
  const VectorXd a = (y - r.transpose() * beta).cwiseProduct(inv_lambda);
  // −log p = ½ (yᵀ a + log|A| + log|Λ| + N log 2π)
  const double log_det_a = 2.0 * llt_a.matrixLLT().diagonal().array().log().sum();
  e->nlml =
      0.5 * (y.dot(a) + log_det_a + lambda.array().log().sum() + static_cast<double>(n) * kLog2Pi);
  if (!std::isfinite(e->nlml)) return fail("the likelihood is not finite");
  const VectorXd va = v * a;
  // the predictive terms: alpha = Kmm⁻¹ Kmn a and both factors
  if (prediction) {
    e->alpha = va;
    llt_kmm.matrixU().solveInPlace(e->alpha);
    e->chol_kmm = llt_kmm.matrixL();
    e->chol_a = llt_a.matrixL();
  }
  if (grad == nullptr) return true;
  // diag W = diag C⁻¹ − a²
  const VectorXd wd = inv_lambda -
                      r.colwise().squaredNorm().transpose().cwiseProduct(inv_lambda.cwiseAbs2()) -
                      a.cwiseAbs2();
  // Ĝ = V W̃ = A⁻¹ V Λ⁻¹ − (V a) aᵀ − V diag(W), with A⁻¹ V = LA⁻ᵀ R
  MatrixXd g = r;
  llt_a.matrixU().solveInPlace(g);
  g = g * inv_lambda.asDiagonal();
  g.noalias() -= va * a.transpose();
  g -= v * wd.asDiagonal();
  // ∂F/∂Kmm = −½ L⁻ᵀ (Ĝ Vᵀ) L⁻¹ and ∂F/∂Kmn = L⁻ᵀ Ĝ
  MatrixXd gm = g * v.transpose();
  llt_kmm.matrixU().solveInPlace(gm);
  gm.transposeInPlace();
  llt_kmm.matrixU().solveInPlace(gm);
  gm *= -0.5;
  llt_kmm.matrixU().solveInPlace(g);
  // chain rule through the kernel: En = ∂F/∂Kmn ∘ Kmn, Em = ∂F/∂Kmm ∘ Kmm
  const MatrixXd en = g.cwiseProduct(kmn);
  const MatrixXd em = gm.cwiseProduct(kmm);
  const VectorXd rs = en.rowwise().sum();
  const VectorXd cs = en.colwise().sum().transpose();
  const VectorXd rsm = em.rowwise().sum();
  const MatrixXd p = xs * en.transpose();    // Σ_n xs_jn En_mn (n_in x M)
  const MatrixXd pm = xbs * em.transpose();  // Σ_m' xbs_jm' Em_mm' (n_in x M)
  const VectorXd rw = rs + 2.0 * rsm;
  grad->log_signal_variance = en.sum() + em.sum() + 0.5 * sf2 * wd.sum();
  grad->log_noise_variance = 0.5 * sn2 * wd.sum();
  // ∂F/∂log ℓ_j = Σ En (xbs_jm − xs_jn)² + Σ Em (xbs_jm − xbs_jm')², expanded
  grad->log_length_scale =
      xbs.cwiseAbs2() * rw - 2.0 * xbs.cwiseProduct(p + pm).rowwise().sum() + xs.cwiseAbs2() * cs;
  // ∂F/∂xb_jm = −(1/ℓ_j) (Σ_n En_mn (xbs_jm − xs_jn) + 2 Σ_m' Em_mm' (xbs_jm − xbs_jm'))
  grad->pseudo_inputs = -(inv_ell.asDiagonal() * (xbs * rw.asDiagonal() - p - 2.0 * pm));
  if (!grad->log_length_scale.allFinite() || !std::isfinite(grad->log_signal_variance) ||
      !std::isfinite(grad->log_noise_variance) || !grad->pseudo_inputs.allFinite()) {
    return fail("the gradient is not finite");
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// the optimisation

// θ = [log ℓ (n_in), log σ_f², log σ_n², pseudo-inputs column by column (n_in M)]
void Pack(const SpgpHyperparameters& h, VectorXd* theta) {
  const Eigen::Index d = h.log_length_scale.size();
  const Eigen::Index nb = h.pseudo_inputs.size();
  theta->resize(d + 2 + nb);
  theta->head(d) = h.log_length_scale;
  (*theta)(d) = h.log_signal_variance;
  (*theta)(d + 1) = h.log_noise_variance;
  theta->tail(nb) = h.pseudo_inputs.reshaped();
}

void Unpack(const VectorXd& theta, SpgpHyperparameters* h) {
  const Eigen::Index d = h->log_length_scale.size();
  h->log_length_scale = theta.head(d);
  h->log_signal_variance = theta(d);
  h->log_noise_variance = theta(d + 1);
  h->pseudo_inputs.reshaped() = theta.tail(h->pseudo_inputs.size());
}

// LBFGSpp's backtracking line search, counting the line searches of this thread: iteration k of
// the solver runs line search k, so the count is the iterations begun
thread_local int t_line_searches = 0;

template <typename Scalar>
class CountingLineSearch {
 public:
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  template <typename Foo>
  static void LineSearch(Foo& f, Scalar& fx, Vector& x, Vector& grad, Scalar& step,
                         const Vector& drt, const Vector& xp,
                         const LBFGSpp::LBFGSParam<Scalar>& param) {
    ++t_line_searches;
    LBFGSpp::LineSearchBacktracking<Scalar>::LineSearch(f, fx, x, grad, step, drt, xp, param);
  }
};

// the objective of L-BFGS: −log p / N and its gradient; remembers the best point evaluated
class Objective {
 public:
  Objective(const MatrixXd& x, const VectorXd& y, double jitter, bool learn_pseudo_inputs,
            const SpgpHyperparameters& start)
      : x_(x), y_(y), jitter_(jitter), learn_pseudo_(learn_pseudo_inputs), h_(start), g_(start) {
    Pack(start, &best_theta_);
  }

  double operator()(const VectorXd& theta, VectorXd& grad) {
    ++evaluations_;
    Unpack(theta, &h_);
    Fitc e;
    if (!EvaluateFitc(h_, x_, y_, jitter_, false, &e, &g_)) {
      // an infeasible trial point: the line search backs off
      grad.setZero(theta.size());
      return std::numeric_limits<double>::infinity();
    }
    const double inv_n = 1.0 / static_cast<double>(y_.size());
    Pack(g_, &grad);
    grad *= inv_n;
    if (!learn_pseudo_) grad.tail(h_.pseudo_inputs.size()).setZero();
    const double f = e.nlml * inv_n;
    if (f < best_f_) {
      best_f_ = f;
      best_theta_ = theta;
    }
    return f;
  }

  const VectorXd& best_theta() const { return best_theta_; }
  int evaluations() const { return evaluations_; }

 private:
  const MatrixXd& x_;
  const VectorXd& y_;
  double jitter_;
  bool learn_pseudo_;
  SpgpHyperparameters h_, g_;
  VectorXd best_theta_;
  double best_f_ = std::numeric_limits<double>::infinity();
  int evaluations_ = 0;
};

// ---------------------------------------------------------------------------------------------
// initial pseudo-inputs

// M distinct samples chosen uniformly (a partial Fisher–Yates shuffle)
MatrixXd RandomSubset(const MatrixXd& x, int m, Rng* rng) {
  std::vector<Eigen::Index> idx(static_cast<std::size_t>(x.cols()));
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = static_cast<Eigen::Index>(i);
  MatrixXd out(x.rows(), m);
  for (int i = 0; i < m; ++i) {
    const auto left = static_cast<std::uint64_t>(idx.size()) - static_cast<std::uint64_t>(i);
    const std::size_t j = static_cast<std::size_t>(i) + static_cast<std::size_t>(rng->Index(left));
    std::swap(idx[static_cast<std::size_t>(i)], idx[j]);
    out.col(i) = x.col(idx[static_cast<std::size_t>(i)]);
  }
  return out;
}

// k-means++ seeding, then Lloyd iterations; an empty cluster keeps its centre
MatrixXd KMeans(const MatrixXd& x, int m, int iterations, Rng* rng) {
  const Eigen::Index n = x.cols();
  MatrixXd c(x.rows(), m);
  // seeding: each next centre drawn with probability proportional to D²
  c.col(0) = x.col(static_cast<Eigen::Index>(rng->Index(static_cast<std::uint64_t>(n))));
  VectorXd d2 = (x.colwise() - c.col(0)).colwise().squaredNorm().transpose();
  for (int k = 1; k < m; ++k) {
    const double total = d2.sum();
    Eigen::Index pick = n - 1;
    if (total > 0.0) {
      const double u = rng->Uniform(0.0, total);
      double acc = 0.0;
      for (Eigen::Index i = 0; i < n; ++i) {
        acc += d2(i);
        if (u < acc) {
          pick = i;
          break;
        }
      }
    } else {
      pick = static_cast<Eigen::Index>(rng->Index(static_cast<std::uint64_t>(n)));
    }
    c.col(k) = x.col(pick);
    d2 = d2.cwiseMin((x.colwise() - c.col(k)).colwise().squaredNorm().transpose());
  }
  // Lloyd: assign to the nearest centre (the first on a tie), move centres to their means
  std::vector<int> label(static_cast<std::size_t>(n), -1);
  MatrixXd sum(x.rows(), m);
  VectorXd count(m);
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Index best = 0;
      (c.colwise() - x.col(i)).colwise().squaredNorm().minCoeff(&best);
      if (label[static_cast<std::size_t>(i)] != static_cast<int>(best)) {
        label[static_cast<std::size_t>(i)] = static_cast<int>(best);
        changed = true;
      }
    }
    if (!changed) break;
    sum.setZero();
    count.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      sum.col(label[static_cast<std::size_t>(i)]) += x.col(i);
      count(label[static_cast<std::size_t>(i)]) += 1.0;
    }
    for (int k = 0; k < m; ++k) {
      if (count(k) > 0.0) c.col(k) = sum.col(k) / count(k);
    }
  }
  return c;
}

// ---------------------------------------------------------------------------------------------
// training

// mean and population standard deviation of each row, each row on its own (so that a row's
// values do not depend on the other rows' through vectorised reductions); throws for a
// constant row
void Standardise(const Eigen::Ref<const MatrixXd>& m, const char* what, VectorXd* mean,
                 VectorXd* sd) {
  mean->resize(m.rows());
  sd->resize(m.rows());
  VectorXd row(m.cols());
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    row = m.row(i).transpose();
    (*mean)(i) = row.mean();
    (*sd)(i) = std::sqrt((row.array() - (*mean)(i)).square().mean());
  }
  for (Eigen::Index i = 0; i < sd->size(); ++i) {
    if (!((*sd)(i) > 1e-12 * std::abs((*mean)(i))) || !std::isfinite((*sd)(i))) {
      throw std::invalid_argument("SPGP: " + std::string(what) + " " + std::to_string(i) +
                                  " is constant over the training data (value " + Num((*mean)(i)) +
                                  "); remove it, a GP cannot normalise or learn from it");
    }
  }
}

// throws naming the first non-finite entry of the samples (columns) of m
void RequireFinite(const Eigen::Ref<const MatrixXd>& m, const char* what) {
  if (m.allFinite()) return;
  for (Eigen::Index i = 0; i < m.cols(); ++i) {
    for (Eigen::Index j = 0; j < m.rows(); ++j) {
      if (!std::isfinite(m(j, i))) {
        throw std::invalid_argument("SPGP: training sample " + std::to_string(i) + " (column " +
                                    std::to_string(i) + ") has a non-finite " + what + " " +
                                    std::to_string(j) + ": " + Num(m(j, i)));
      }
    }
  }
}

// the initial hyperparameters of output `k`
SpgpHyperparameters InitialHyperparameters(const SpgpConfig& config, const MatrixXd& xn, int k) {
  const auto d = static_cast<int>(xn.rows());
  SpgpHyperparameters h;
  const double ell =
      config.init_length_scale ? *config.init_length_scale : std::sqrt(static_cast<double>(d));
  h.log_length_scale = VectorXd::Constant(d, std::log(ell));
  h.log_signal_variance = std::log(config.init_signal_variance);
  h.log_noise_variance = std::log(config.init_noise_variance);
  Rng rng(config.seed, "spgp_pseudo_inputs_" + std::to_string(k));
  if (config.init == SpgpInit::kRandom) {
    h.pseudo_inputs = RandomSubset(xn, config.pseudo_inputs, &rng);
  } else {
    h.pseudo_inputs = KMeans(xn, config.pseudo_inputs, config.kmeans_iterations, &rng);
  }
  return h;
}

// the prediction terms of h on (xn, yn), whose evaluation must succeed
SpgpOutputModel MakeOutputModel(const SpgpHyperparameters& h, const MatrixXd& xn,
                                const VectorXd& yn, double jitter, int k) {
  Fitc e;
  if (!EvaluateFitc(h, xn, yn, jitter, true, &e, nullptr)) {
    throw std::runtime_error("SPGP output " + std::to_string(k) + ": " + e.failure);
  }
  SpgpOutputModel o;
  o.hyper = h;
  o.inv_length_scale = (-h.log_length_scale.array()).exp().matrix();
  o.scaled_pseudo_inputs = o.inv_length_scale.asDiagonal() * h.pseudo_inputs;
  o.signal_variance = std::exp(h.log_signal_variance);
  o.noise_variance = std::exp(h.log_noise_variance);
  o.alpha = std::move(e.alpha);
  o.chol_kmm = std::move(e.chol_kmm);
  o.chol_a = std::move(e.chol_a);
  o.fit.log_marginal_likelihood = -e.nlml;
  return o;
}

// one output's sparse GP on normalised data
SpgpOutputModel TrainOutput(const SpgpConfig& config, const MatrixXd& xn, const VectorXd& yn,
                            int k) {
  const auto t0 = std::chrono::steady_clock::now();
  SpgpHyperparameters h = InitialHyperparameters(config, xn, k);
  // the initial point must be feasible
  Fitc e0;
  if (!EvaluateFitc(h, xn, yn, config.jitter, false, &e0, nullptr)) {
    throw std::runtime_error("SPGP output " + std::to_string(k) +
                             ": at the initial hyperparameters " + e0.failure +
                             "; raise \"jitter\" or check the data for degenerate inputs");
  }
  SpgpFitInfo fit;
  fit.evaluations = 1;
  fit.stop = "not_optimised";
  // L-BFGS on −log p / N
  if (config.iterations > 0) {
    LBFGSpp::LBFGSParam<double> param;
    param.m = 10;
    param.epsilon = config.gradient_tolerance;
    param.epsilon_rel = 0.0;
    param.past = 5;
    param.delta = 1e-10;
    param.max_iterations = config.iterations;
    param.max_linesearch = 40;
    param.linesearch = LBFGSpp::LBFGS_LINESEARCH_BACKTRACKING_WOLFE;
    LBFGSpp::LBFGSSolver<double, CountingLineSearch> solver(param);
    Objective objective(xn, yn, config.jitter, config.learn_pseudo_inputs, h);
    VectorXd theta;
    Pack(h, &theta);
    double fx = 0.0;
    t_line_searches = 0;
    // LBFGSpp throws when the line search cannot make progress; keep the best point seen then
    try {
      fit.iterations = solver.minimize(objective, theta, fx);
      fit.stop = fit.iterations >= config.iterations ? "max_iterations" : "converged";
    } catch (const std::exception& ex) {
      fit.iterations = std::max(0, t_line_searches - 1);
      fit.stop = std::string("stopped: ") + ex.what();
    }
    Unpack(objective.best_theta(), &h);
    fit.evaluations += objective.evaluations();
  }
  SpgpOutputModel o = MakeOutputModel(h, xn, yn, config.jitter, k);
  fit.initial_log_marginal_likelihood = -e0.nlml;
  fit.log_marginal_likelihood = o.fit.log_marginal_likelihood;
  fit.train_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.fit = fit;
  return o;
}

// ---------------------------------------------------------------------------------------------
// prediction

void PredictImpl(const SpgpModel& model, SpgpWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
                 Eigen::Ref<VectorXd> mean, Eigen::Ref<VectorXd>* stddev) {
  ADB_CHECK_SIZE(x.size(), model.n_in);
  ADB_CHECK_SIZE(mean.size(), model.n_out);
  if (stddev != nullptr) ADB_CHECK_SIZE(stddev->size(), model.n_out);
  ADB_CHECK_SIZE(ws->n_in(), model.n_in);
  ADB_CHECK_SIZE(ws->n_out(), model.n_out);
  ADB_CHECK_SIZE(ws->n_pseudo(), model.n_pseudo());
  const Eigen::Index m = ws->k.size();
  ws->xn = (x - model.x_mean).cwiseQuotient(model.x_std);
  for (int k = 0; k < model.n_out; ++k) {
    const SpgpOutputModel& o = model.out[static_cast<std::size_t>(k)];
    // k(x, pseudo-inputs), then the mean k ᵀ alpha
    ws->xs = ws->xn.cwiseProduct(o.inv_length_scale);
    for (Eigen::Index i = 0; i < m; ++i) {
      ws->k(i) = o.signal_variance *
                 std::exp(-0.5 * (o.scaled_pseudo_inputs.col(i) - ws->xs).squaredNorm());
    }
    mean(k) = model.y_mean(k) + model.y_std(k) * ws->k.dot(o.alpha);
    if (stddev == nullptr) continue;
    // variance σ_f² − |L⁻¹ k|² + |LA⁻¹ L⁻¹ k|² + σ_n²
    ws->w = ws->k;
    o.chol_kmm.triangularView<Eigen::Lower>().solveInPlace(ws->w);
    const double q = ws->w.squaredNorm();
    o.chol_a.triangularView<Eigen::Lower>().solveInPlace(ws->w);
    const double latent = std::max(0.0, o.signal_variance - q + ws->w.squaredNorm());
    (*stddev)(k) = model.y_std(k) * std::sqrt(latent + o.noise_variance);
  }
}

// ---------------------------------------------------------------------------------------------
// JSON

json VectorToJson(const VectorXd& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
  return out;
}

json MatrixToJson(const MatrixXd& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) rows.push_back(VectorToJson(m.row(i).transpose()));
  return rows;
}

const json& Need(const json& j, const char* k, const std::string& file, const std::string& path) {
  if (!j.is_object() || !j.contains(k)) {
    throw ConfigError(file, path, std::string("missing key \"") + k + "\"");
  }
  return j.at(k);
}

std::string Key(const std::string& path, const char* k) {
  return path.empty() ? std::string(k) : path + "." + k;
}

double ReadNumber(const json& j, const char* k, const std::string& file, const std::string& path) {
  const json& v = Need(j, k, file, path);
  if (!v.is_number() || !std::isfinite(v.get<double>())) {
    throw ConfigError(file, Key(path, k), "must be a finite number");
  }
  return v.get<double>();
}

long ReadInteger(const json& j, const char* k, long lo, long hi, const std::string& file,
                 const std::string& path) {
  const json& v = Need(j, k, file, path);
  if (!v.is_number_integer() || v.get<long long>() < lo || v.get<long long>() > hi) {
    throw ConfigError(file, Key(path, k),
                      "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                          "], got " + v.dump());
  }
  return static_cast<long>(v.get<long long>());
}

VectorXd ReadVector(const json& j, const char* k, Eigen::Index n, const std::string& file,
                    const std::string& path) {
  const json& v = Need(j, k, file, path);
  const std::string key = Key(path, k);
  if (!v.is_array() || static_cast<Eigen::Index>(v.size()) != n) {
    throw ConfigError(file, key, "must be an array of " + std::to_string(n) + " numbers");
  }
  VectorXd out(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const json& e = v[static_cast<std::size_t>(i)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      throw ConfigError(file, key + "[" + std::to_string(i) + "]", "must be a finite number");
    }
    out(i) = e.get<double>();
  }
  return out;
}

MatrixXd ReadMatrix(const json& j, const char* k, Eigen::Index rows, Eigen::Index cols,
                    const std::string& file, const std::string& path) {
  const json& v = Need(j, k, file, path);
  const std::string key = Key(path, k);
  if (!v.is_array() || static_cast<Eigen::Index>(v.size()) != rows) {
    throw ConfigError(file, key, "must be an array of " + std::to_string(rows) + " rows");
  }
  MatrixXd out(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const std::string ki = key + "[" + std::to_string(i) + "]";
    const json& row = v[static_cast<std::size_t>(i)];
    if (!row.is_array() || static_cast<Eigen::Index>(row.size()) != cols) {
      throw ConfigError(file, ki, "must be an array of " + std::to_string(cols) + " numbers");
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      const json& e = row[static_cast<std::size_t>(c)];
      if (!e.is_number() || !std::isfinite(e.get<double>())) {
        throw ConfigError(file, ki + "[" + std::to_string(c) + "]", "must be a finite number");
      }
      out(i, c) = e.get<double>();
    }
  }
  return out;
}

}  // namespace

SpgpModel TrainSpgp(const SpgpConfig& config, const Eigen::Ref<const MatrixXd>& x,
                    const Eigen::Ref<const MatrixXd>& y) {
  ValidateSpgpConfig(config);
  // shapes and finiteness of the data
  if (x.rows() < 1 || y.rows() < 1 || x.cols() != y.cols()) {
    throw std::invalid_argument("SPGP: x (" + std::to_string(x.rows()) + " x " +
                                std::to_string(x.cols()) + ") and y (" + std::to_string(y.rows()) +
                                " x " + std::to_string(y.cols()) +
                                ") need >= 1 row each and one column per sample");
  }
  if (x.cols() < config.pseudo_inputs) {
    throw ConfigError("", "pseudo_inputs",
                      "is " + std::to_string(config.pseudo_inputs) + " but there are only " +
                          std::to_string(x.cols()) + " training samples; need M <= N");
  }
  RequireFinite(x, "input");
  RequireFinite(y, "output");
  // normalise inputs and outputs per row
  SpgpModel model;
  model.config = config;
  model.n_in = static_cast<int>(x.rows());
  model.n_out = static_cast<int>(y.rows());
  model.n_train = static_cast<long>(x.cols());
  Standardise(x, "input", &model.x_mean, &model.x_std);
  Standardise(y, "output", &model.y_mean, &model.y_std);
  const MatrixXd xn = (x.colwise() - model.x_mean).array().colwise() / model.x_std.array();
  // one independent GP per output
  model.out.reserve(static_cast<std::size_t>(model.n_out));
  for (int k = 0; k < model.n_out; ++k) {
    const VectorXd yn =
        ((y.row(k).transpose().array() - model.y_mean(k)) / model.y_std(k)).matrix();
    SpgpOutputModel o = TrainOutput(config, xn, yn, k);
    // likelihoods in the units of the data
    const double log_scale = static_cast<double>(model.n_train) * std::log(model.y_std(k));
    o.fit.initial_log_marginal_likelihood -= log_scale;
    o.fit.log_marginal_likelihood -= log_scale;
    model.out.push_back(std::move(o));
  }
  return model;
}

void Predict(const SpgpModel& model, SpgpWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
             Eigen::Ref<VectorXd> mean) {
  PredictImpl(model, ws, x, mean, nullptr);
}

void Predict(const SpgpModel& model, SpgpWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
             Eigen::Ref<VectorXd> mean, Eigen::Ref<VectorXd> stddev) {
  PredictImpl(model, ws, x, mean, &stddev);
}

double SpgpNegLogMarginalLikelihood(const SpgpHyperparameters& h,
                                    const Eigen::Ref<const MatrixXd>& x,
                                    const Eigen::Ref<const VectorXd>& y, double jitter,
                                    SpgpHyperparameters* gradient) {
  if (h.pseudo_inputs.rows() != h.log_length_scale.size() ||
      x.rows() != h.log_length_scale.size() || x.cols() != y.size() || h.pseudo_inputs.cols() < 1 ||
      x.cols() < 1) {
    throw std::invalid_argument(
        "SpgpNegLogMarginalLikelihood: need x (n_in x N), y (N), pseudo-inputs (n_in x M), "
        "log_length_scale (n_in) with N, M >= 1");
  }
  if (gradient != nullptr) *gradient = h;
  Fitc e;
  if (!EvaluateFitc(h, x, y, jitter, false, &e, gradient)) {
    throw std::runtime_error("SPGP likelihood: " + e.failure);
  }
  return e.nlml;
}

json SpgpModelToJson(const SpgpModel& model) {
  json j;
  j["format"] = "adaptbench-spgp";
  j["format_version"] = kSpgpFormatVersion;
  j["config"] = SpgpConfigToJson(model.config);
  j["n_in"] = model.n_in;
  j["n_out"] = model.n_out;
  j["n_train"] = model.n_train;
  j["n_pseudo"] = model.n_pseudo();
  j["x_mean"] = VectorToJson(model.x_mean);
  j["x_std"] = VectorToJson(model.x_std);
  j["y_mean"] = VectorToJson(model.y_mean);
  j["y_std"] = VectorToJson(model.y_std);
  j["outputs"] = json::array();
  for (const SpgpOutputModel& o : model.out) {
    json jo;
    jo["log_length_scale"] = VectorToJson(o.hyper.log_length_scale);
    jo["log_signal_variance"] = o.hyper.log_signal_variance;
    jo["log_noise_variance"] = o.hyper.log_noise_variance;
    jo["pseudo_inputs"] = MatrixToJson(o.hyper.pseudo_inputs.transpose());
    jo["alpha"] = VectorToJson(o.alpha);
    jo["chol_kmm"] = MatrixToJson(o.chol_kmm);
    jo["chol_a"] = MatrixToJson(o.chol_a);
    jo["fit"] = {{"initial_log_marginal_likelihood", o.fit.initial_log_marginal_likelihood},
                 {"log_marginal_likelihood", o.fit.log_marginal_likelihood},
                 {"iterations", o.fit.iterations},
                 {"evaluations", o.fit.evaluations},
                 {"train_s", o.fit.train_s},
                 {"stop", o.fit.stop}};
    j["outputs"].push_back(std::move(jo));
  }
  return j;
}

SpgpModel SpgpModelFromJson(const json& j, const std::string& file) {
  if (!j.is_object()) throw ConfigError(file, "", "an SPGP model must be a JSON object");
  if (Need(j, "format", file, "") != "adaptbench-spgp") {
    throw ConfigError(file, "format", "must be \"adaptbench-spgp\"");
  }
  if (ReadInteger(j, "format_version", 0, 1000000, file, "") != kSpgpFormatVersion) {
    throw ConfigError(file, "format_version",
                      "unsupported; this build reads " + std::to_string(kSpgpFormatVersion));
  }
  SpgpModel model;
  model.config = ParseSpgpConfig(Need(j, "config", file, ""), file, "config");
  model.n_in = static_cast<int>(ReadInteger(j, "n_in", 1, 100000, file, ""));
  model.n_out = static_cast<int>(ReadInteger(j, "n_out", 1, 100000, file, ""));
  model.n_train = ReadInteger(j, "n_train", 1, 1000000000L, file, "");
  const auto m = static_cast<Eigen::Index>(ReadInteger(j, "n_pseudo", 1, 1000000, file, ""));
  model.x_mean = ReadVector(j, "x_mean", model.n_in, file, "");
  model.x_std = ReadVector(j, "x_std", model.n_in, file, "");
  model.y_mean = ReadVector(j, "y_mean", model.n_out, file, "");
  model.y_std = ReadVector(j, "y_std", model.n_out, file, "");
  if (!(model.x_std.array() > 0.0).all() || !(model.y_std.array() > 0.0).all()) {
    throw ConfigError(file, "x_std", "x_std and y_std must be > 0");
  }
  const json& outs = Need(j, "outputs", file, "");
  if (!outs.is_array() || static_cast<int>(outs.size()) != model.n_out) {
    throw ConfigError(file, "outputs",
                      "must be an array of n_out = " + std::to_string(model.n_out) + " entries");
  }
  for (int k = 0; k < model.n_out; ++k) {
    const json& jo = outs[static_cast<std::size_t>(k)];
    const std::string po = "outputs[" + std::to_string(k) + "]";
    SpgpOutputModel o;
    o.hyper.log_length_scale = ReadVector(jo, "log_length_scale", model.n_in, file, po);
    o.hyper.log_signal_variance = ReadNumber(jo, "log_signal_variance", file, po);
    o.hyper.log_noise_variance = ReadNumber(jo, "log_noise_variance", file, po);
    o.hyper.pseudo_inputs = ReadMatrix(jo, "pseudo_inputs", m, model.n_in, file, po).transpose();
    o.alpha = ReadVector(jo, "alpha", m, file, po);
    o.chol_kmm = ReadMatrix(jo, "chol_kmm", m, m, file, po);
    o.chol_a = ReadMatrix(jo, "chol_a", m, m, file, po);
    // the derived prediction terms, computed as MakeOutputModel does
    o.inv_length_scale = (-o.hyper.log_length_scale.array()).exp().matrix();
    o.scaled_pseudo_inputs = o.inv_length_scale.asDiagonal() * o.hyper.pseudo_inputs;
    o.signal_variance = std::exp(o.hyper.log_signal_variance);
    o.noise_variance = std::exp(o.hyper.log_noise_variance);
    if (!o.inv_length_scale.allFinite() || !std::isfinite(o.signal_variance) ||
        !std::isfinite(o.noise_variance) || !(o.chol_kmm.diagonal().array() > 0.0).all() ||
        !(o.chol_a.diagonal().array() > 0.0).all()) {
      throw ConfigError(file, po, "hyperparameters out of range or a factor not positive");
    }
    const json& jf = Need(jo, "fit", file, po);
    const std::string pf = po + ".fit";
    o.fit.initial_log_marginal_likelihood =
        ReadNumber(jf, "initial_log_marginal_likelihood", file, pf);
    o.fit.log_marginal_likelihood = ReadNumber(jf, "log_marginal_likelihood", file, pf);
    o.fit.iterations = static_cast<int>(ReadInteger(jf, "iterations", 0, 1000000000L, file, pf));
    o.fit.evaluations = static_cast<int>(ReadInteger(jf, "evaluations", 0, 1000000000L, file, pf));
    o.fit.train_s = ReadNumber(jf, "train_s", file, pf);
    const json& stop = Need(jf, "stop", file, pf);
    if (!stop.is_string()) throw ConfigError(file, pf + ".stop", "must be a string");
    o.fit.stop = stop.get<std::string>();
    model.out.push_back(std::move(o));
  }
  return model;
}

void SaveSpgpModel(const SpgpModel& model, const std::filesystem::path& path) {
  WriteFileAtomic(path, SpgpModelToJson(model).dump() + "\n");
}

SpgpModel LoadSpgpModel(const std::filesystem::path& path) {
  return SpgpModelFromJson(ReadJsonFile(path), path.string());
}

}  // namespace adb::learn
