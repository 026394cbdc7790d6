#include "learn/lwpr.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/check.h"
#include "common/config_error.h"
#include "common/json_io.h"
#include "learn/lwpr_internal.h"
#include "learn/lwpr_scan.h"

namespace adb::learn {
namespace {

using Eigen::Index;
using Eigen::Map;
using Eigen::MatrixXd;
using Eigen::VectorXd;
using RowMajorMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// smallest denominators the update and the confidence bounds divide by
constexpr double kTinySs2 = 1e-300;
constexpr double kTinyOneMinusH = 1e-10;
constexpr double kTinyDof = 1e-10;

// ---------------------------------------------------------------------------------------------
// field layout: one contiguous buffer per field, sections in this order

enum Section {
  kMeanX,
  kVarX,
  kFieldMetric,
  kAlpha,
  kB,
  kHm,  // fixed part
  kU,
  kP,
  kSXresYres,
  kSSXres,  // n_in x n_reg each
  kBeta,
  kSSs2,
  kSSYres,
  kH,
  kR,
  kSumW,
  kSumECv2,
  kNData,
  kLambda,
  kS,  // n_reg each
  kNumSections
};

constexpr const char* kSectionNames[kNumSections] = {
    "mean_x", "var_x",     "metric_field", "alpha",  "b",      "h",      "U",
    "P",      "SXresYres", "SSXres",       "beta",   "SSs2",   "SSYres", "H",
    "r",      "sum_w",     "sum_e_cv2",    "n_data", "lambda", "s"};

struct Layout {
  Index offset[kNumSections + 1];
  Index size(int s) const { return offset[s + 1] - offset[s]; }
  Index total() const { return offset[kNumSections]; }
};

Layout MakeLayout(int n, int r, bool diag) {
  const Index m = diag ? n : static_cast<Index>(n) * n;
  Layout l{};
  Index sizes[kNumSections];
  sizes[kMeanX] = n;
  sizes[kVarX] = n;
  sizes[kFieldMetric] = m;  // M's diagonal (diag_only) or D (full)
  sizes[kAlpha] = m;
  sizes[kB] = m;
  sizes[kHm] = m;
  for (int s = kU; s <= kSSXres; ++s) sizes[s] = static_cast<Index>(n) * r;
  for (int s = kBeta; s <= kS; ++s) sizes[s] = r;
  l.offset[0] = 0;
  for (int s = 0; s < kNumSections; ++s) l.offset[s + 1] = l.offset[s] + sizes[s];
  return l;
}

// raw views of a field's sections (the same layout as MakeLayout, without the table)
template <typename T>
struct FieldPtrT {
  FieldPtrT(T* p, int n, int r, bool diag) {
    const std::size_t un = static_cast<std::size_t>(n);
    const std::size_t m = diag ? un : un * un;
    const std::size_t nr = un * static_cast<std::size_t>(r);
    const std::size_t ur = static_cast<std::size_t>(r);
    mean_x = p;
    var_x = mean_x + un;
    fmetric = var_x + un;
    alpha = fmetric + m;
    b = alpha + m;
    hm = b + m;
    U = hm + m;
    P = U + nr;
    SXY = P + nr;
    SSX = SXY + nr;
    beta = SSX + nr;
    SSs2 = beta + ur;
    SSYres = SSs2 + ur;
    H = SSYres + ur;
    r_ = H + ur;
    sum_w = r_ + ur;
    sum_e_cv2 = sum_w + ur;
    n_data = sum_e_cv2 + ur;
    lambda = n_data + ur;
    s = lambda + ur;
  }
  T* mean_x;
  T* var_x;
  T* fmetric;  // M's diagonal (diag_only) or D column-major (full)
  T* alpha;
  T* b;
  T* hm;
  T* U;  // n_in x n_reg column-major, likewise P, SXY (SXresYres), SSX (SSXres)
  T* P;
  T* SXY;
  T* SSX;
  T* beta;
  T* SSs2;
  T* SSYres;
  T* H;
  T* r_;
  T* sum_w;
  T* sum_e_cv2;
  T* n_data;
  T* lambda;
  T* s;
};
using FieldPtr = FieldPtrT<double>;
using ConstFieldPtr = FieldPtrT<const double>;

inline FieldPtr Ptr(LwprField* f, int n, bool diag) {
  return FieldPtr(f->data.data(), n, f->n_reg, diag);
}
inline ConstFieldPtr Ptr(const LwprField& f, int n, bool diag) {
  return ConstFieldPtr(f.data.data(), n, f.n_reg, diag);
}

// the guarded reciprocal of a projection's SSs2
inline double InvSs2(double ss2) { return ss2 > kTinySs2 ? 1.0 / ss2 : 0.0; }

// a projection has seen enough data for its derivative terms
inline bool DerivativeOk(double n_data, double lambda) { return n_data * (1.0 - lambda) > 0.1; }

// ---------------------------------------------------------------------------------------------
// the scan's arrays (LwprSubModel::centre, and LwprSubModel::metric with diag_only) are blocked
// by kLanes fields: entry j of field k at BlockBase(n, k) + j kLanes, so that the scan computes
// the quadratic forms of kLanes fields at once. Unused lanes of the last block hold zeros.

constexpr int kLanes = internal::kScanLanes;

inline std::size_t BlockBase(int n, int k) {
  const std::size_t uk = static_cast<std::size_t>(k);
  return (uk / kLanes) * kLanes * static_cast<std::size_t>(n) + uk % kLanes;
}

// appends the scan entries of field k = sub->n_rf() (the next one): centre c, metric (D's
// diagonal with diag_only, else M row-major)
void AppendScanEntries(const LwprConfig& cfg, LwprSubModel* sub, const double* c,
                       const double* metric) {
  const int n = cfg.n_in;
  const int k = sub->n_rf();
  const std::size_t block = static_cast<std::size_t>(kLanes) * static_cast<std::size_t>(n);
  if (k % kLanes == 0) {
    sub->centre.resize(sub->centre.size() + block, 0.0);
    if (cfg.diag_only) sub->metric.resize(sub->metric.size() + block, 0.0);
  }
  const std::size_t base = BlockBase(n, k);
  for (int j = 0; j < n; ++j) sub->centre[base + static_cast<std::size_t>(j) * kLanes] = c[j];
  if (cfg.diag_only) {
    for (int j = 0; j < n; ++j)
      sub->metric[base + static_cast<std::size_t>(j) * kLanes] = metric[j];
  } else {
    sub->metric.insert(sub->metric.end(), metric, metric + static_cast<std::ptrdiff_t>(n) * n);
  }
}

// copies field k's entries of a blocked array into out (n)
void GatherBlocked(const std::vector<double>& a, int n, int k, double* out) {
  const std::size_t base = BlockBase(n, k);
  for (int j = 0; j < n; ++j) out[j] = a[base + static_cast<std::size_t>(j) * kLanes];
}

// removes field k of n_rf from a blocked array, moving the later fields down one slot
void RemoveBlocked(std::vector<double>* a, int n, int n_rf, int k) {
  for (int kk = k; kk + 1 < n_rf; ++kk) {
    const std::size_t to = BlockBase(n, kk), from = BlockBase(n, kk + 1);
    for (int j = 0; j < n; ++j) {
      (*a)[to + static_cast<std::size_t>(j) * kLanes] =
          (*a)[from + static_cast<std::size_t>(j) * kLanes];
    }
  }
  const std::size_t last = BlockBase(n, n_rf - 1);
  for (int j = 0; j < n; ++j) (*a)[last + static_cast<std::size_t>(j) * kLanes] = 0.0;
  if ((n_rf - 1) % kLanes == 0) a->resize(a->size() - static_cast<std::size_t>(kLanes) * n);
}

// ---------------------------------------------------------------------------------------------
// kernels

inline double KernelW(LwprKernel k, double q) {
  if (k == LwprKernel::kGaussian) return std::exp(-0.5 * q);
  const double a = 1.0 - 0.25 * q;
  return a > 0.0 ? a * a : 0.0;
}

// the first and second derivative of w in q, given w and q
inline void KernelDerivs(LwprKernel k, double w, double q, double* dwdq, double* ddwdqdq) {
  if (k == LwprKernel::kGaussian) {
    *dwdq = -0.5 * w;
    *ddwdqdq = 0.25 * w;
    return;
  }
  const double a = 1.0 - 0.25 * q;
  *dwdq = a > 0.0 ? -0.5 * a : 0.0;
  *ddwdqdq = a > 0.0 ? 0.125 : 0.0;
}

// the squared distance beyond which w <= t for sure (with margin for rounding in exp)
double StopDistance(LwprKernel k, double t) {
  const double q = k == LwprKernel::kGaussian ? -2.0 * std::log(t) : 4.0 * (1.0 - std::sqrt(t));
  return q * (1.0 + 1e-9) + 1e-12;
}

#ifdef ADB_CHECK_MALLOC
// structural changes (a new field or projection) may allocate even inside a no-malloc test
class AllowMallocHere {
 public:
  AllowMallocHere() : previous_(Eigen::internal::set_is_malloc_allowed(true)) {}
  ~AllowMallocHere() { Eigen::internal::set_is_malloc_allowed(previous_); }
  AllowMallocHere(const AllowMallocHere&) = delete;
  AllowMallocHere& operator=(const AllowMallocHere&) = delete;

 private:
  bool previous_;
};
#else
struct AllowMallocHere {};
#endif

// ---------------------------------------------------------------------------------------------
// the activation scan: the one loop over every field

// two doubles in one SIMD register (SSE2 on x86-64), with elementwise arithmetic
using Lanes = double __attribute__((vector_size(2 * sizeof(double))));

// true when neither lane of q is below the lane of stop
inline bool NoneBelow(Lanes q, Lanes stop) {
#if defined(__SSE2__)
  return _mm_movemask_pd(reinterpret_cast<__m128d>(q < stop)) == 0;
#else
  const auto in = q < stop;
  return (in[0] | in[1]) == 0;
#endif
}

// the diagonal-D scan of lwpr_scan.h (internal::ScanDiagAvx2) for the baseline instruction
// set: the four lanes of a block as two halves in a Lanes register each, with the same
// operations per lane;
// xx: scratch for x with every entry twice (2 n)
template <int kN>
int ScanDiagBlocks(const double* c, const double* met, const double* x, double* xx, int n_run,
                   int n_rf, double q_stop, int* index, double* q_out) {
  static_assert(kLanes == 4, "a block is two Lanes registers");
  const int n = kN > 0 ? kN : n_run;
  const std::size_t block = static_cast<std::size_t>(kLanes) * static_cast<std::size_t>(n);
  const auto load = [](const double* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  for (int j = 0; j < n; ++j) xx[2 * j] = xx[2 * j + 1] = x[j];
  const Lanes stop = {q_stop, q_stop};
  int m = 0;
  for (int k0 = 0; k0 < n_rf; k0 += kLanes, c += block, met += block) {
    // the two halves of the block (lanes 0-1, 2-3) one after the other, each stopping on its own
    for (int h = 0; h < kLanes && k0 + h < n_rf; h += 2) {
      const double* ch = c + h;
      const double* mh = met + h;
      Lanes q = {0.0, 0.0};
      int j = 0;
      bool all_out = false;
      for (; j + 2 <= n; j += 2) {
        const Lanes d0 = load(xx + 2 * j) - load(ch + 4 * j);
        const Lanes d1 = load(xx + 2 * j + 2) - load(ch + 4 * j + 4);
        q += load(mh + 4 * j) * d0 * d0;
        q += load(mh + 4 * j + 4) * d1 * d1;
        if (NoneBelow(q, stop)) {
          all_out = true;
          break;
        }
      }
      if (all_out) continue;
      if (j < n) {
        const Lanes dj = load(xx + 2 * j) - load(ch + 4 * j);
        q += load(mh + 4 * j) * dj * dj;
      }
      const int lanes = std::min(2, n_rf - k0 - h);
      for (int b = 0; b < lanes; ++b) {
        if (q[b] < q_stop) {
          index[m] = k0 + h + b;
          q_out[m] = q[b];
          ++m;
        }
      }
    }
  }
  return m;
}

#if defined(ADB_LEARN_AVX2)
// AVX2 where the CPU has it, unless the environment sets ADB_LWPR_NO_AVX2 (to measure the
// baseline code on the same machine; the results are the same bit for bit)
const bool kHaveAvx2 = [] {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") != 0 && std::getenv("ADB_LWPR_NO_AVX2") == nullptr;
}();
#else
constexpr bool kHaveAvx2 = false;
#endif

// collects the fields with w > w_cutoff in ascending index order. A field's squared distance
// is a sum of nonnegative terms (D_jj dx_j² with diagonal D, (M dx)_i² with D = MᵀM), so the
// partial sum is a lower bound: once it reaches the distance at which w <= w_cutoff the field
// is skipped. A completed sum is computed in the same order either way, so the bound changes
// which fields are visited to the end, never a result. With diagonal D the sums of the kLanes
// fields of a block are computed side by side (two at a time in one SIMD register), each in
// index order as alone; the block stops when every lane's partial sum has reached the bound
// (checked after every second term), and a lane that reached it earlier is skipped at the end,
// its sum having only grown (the terms are nonnegative).
template <int kN>
void Scan(const LwprConfig& cfg, const LwprSubModel& sub, LwprWorkspace* ws, bool specialise) {
  const double* x = ws->xn.data();
  double* dx = ws->dx.data();
  std::vector<LwprActive>* active = &ws->active;
  active->clear();
  const double q_stop = cfg.scan_bound ? StopDistance(cfg.kernel, cfg.w_cutoff)
                                       : std::numeric_limits<double>::infinity();
  const int n = kN > 0 ? kN : cfg.n_in;
  const int n_rf = sub.n_rf();
  const double* c = sub.centre.data();
  const double* met = sub.metric.data();
  if (cfg.diag_only) {
    if (ws->scan_index.size() < static_cast<std::size_t>(n_rf)) {
      [[maybe_unused]] AllowMallocHere allow;  // only when the model outgrew its max_fields
      ws->scan_index.resize(static_cast<std::size_t>(n_rf));
      ws->scan_q.resize(n_rf);
    }
    int* index = ws->scan_index.data();
    double* qs = ws->scan_q.data();
    const int m =
        specialise && kHaveAvx2
            ? internal::ScanDiagAvx2(c, met, x, n, n_rf, q_stop, index, qs)
            : ScanDiagBlocks<kN>(c, met, x, ws->x_lanes.data(), n, n_rf, q_stop, index, qs);
    for (int i = 0; i < m; ++i) {
      const double w = KernelW(cfg.kernel, qs[i]);
      if (w > cfg.w_cutoff) active->push_back({index[i], w, qs[i]});
    }
    return;
  }
  if constexpr (kN == 2) {
    // full D at two inputs, the loop below written out: the same operations in the same order
    const double x0 = x[0], x1 = x[1];
    for (int k = 0; k < n_rf; ++k, met += 4) {
      const double* ck = c + BlockBase(2, k);
      const double d0 = x0 - ck[0], d1 = x1 - ck[kLanes];
      const double v0 = 0.0 + met[0] * d0 + met[1] * d1;
      double q = 0.0 + v0 * v0;
      if (q >= q_stop) continue;
      const double v1 = 0.0 + met[3] * d1;
      q += v1 * v1;
      if (q >= q_stop) continue;
      const double w = KernelW(cfg.kernel, q);
      if (w > cfg.w_cutoff) active->push_back({k, w, q});
    }
    return;
  }
  const std::size_t nn = static_cast<std::size_t>(n) * n;
  for (int k = 0; k < n_rf; ++k, met += nn) {
    const double* ck = c + BlockBase(n, k);
    for (int j = 0; j < n; ++j) dx[j] = x[j] - ck[static_cast<std::size_t>(j) * kLanes];
    double q = 0.0;
    int i = 0;
    for (; i < n; ++i) {
      const double* row = met + static_cast<std::size_t>(i) * n;
      double v = 0.0;
      for (int j = i; j < n; ++j) v += row[j] * dx[j];
      q += v * v;
      if (q >= q_stop) break;
    }
    if (i < n) continue;
    const double w = KernelW(cfg.kernel, q);
    if (w > cfg.w_cutoff) active->push_back({k, w, q});
  }
}

// ---------------------------------------------------------------------------------------------
// creating, growing and removing fields

// a new field centred at c with target y; metric and rates from field `tmpl` or the config
void AddField(const LwprConfig& cfg, LwprSubModel* sub, const double* c, double y, int tmpl) {
  [[maybe_unused]] AllowMallocHere allow;
  const int n = cfg.n_in;
  const int r = cfg.effective_n_reg();
  const bool diag = cfg.diag_only;
  const std::size_t m = diag ? static_cast<std::size_t>(n) : static_cast<std::size_t>(n) * n;
  LwprField f;
  f.n_reg = r;
  f.beta0 = y;
  f.data.setZero(MakeLayout(n, r, diag).total());
  FieldPtr v = Ptr(&f, n, diag);
  // metric, learning rates and their memory terms
  std::vector<double> scan_metric(m, 0.0);
  if (tmpl >= 0) {
    const ConstFieldPtr tv = Ptr(sub->rfs[static_cast<std::size_t>(tmpl)], n, diag);
    std::copy(tv.fmetric, tv.fmetric + m, v.fmetric);
    std::copy(tv.alpha, tv.alpha + m, v.alpha);
    std::copy(tv.b, tv.b + m, v.b);
    std::copy(tv.hm, tv.hm + m, v.hm);
    if (diag) {
      GatherBlocked(sub->metric, n, tmpl, scan_metric.data());
    } else {
      const double* src = sub->metric.data() + static_cast<std::size_t>(tmpl) * m;
      std::copy(src, src + m, scan_metric.begin());
    }
  } else if (diag) {
    for (int j = 0; j < n; ++j) {
      v.fmetric[j] = std::sqrt(cfg.init_D(j, j));
      scan_metric[static_cast<std::size_t>(j)] = cfg.init_D(j, j);
      v.alpha[j] = cfg.init_alpha(j, j);
      v.b[j] = std::log(v.alpha[j] + 1e-10);
    }
  } else {
    // M = upper Cholesky factor of init_D, so that MᵀM = init_D
    const MatrixXd u = cfg.init_D.llt().matrixU();
    Map<MatrixXd>(v.fmetric, n, n) = cfg.init_D;
    Map<RowMajorMatrixXd>(scan_metric.data(), n, n) = u;
    Map<MatrixXd> alpha(v.alpha, n, n), b(v.b, n, n);
    alpha = cfg.init_alpha.triangularView<Eigen::Upper>();
    for (int col = 0; col < n; ++col) {
      for (int row = 0; row <= col; ++row) b(row, col) = std::log(alpha(row, col) + 1e-10);
    }
  }
  // PLS statistics: U = P = the first r unit vectors
  for (int i = 0; i < r; ++i) {
    v.U[static_cast<std::size_t>(i) * n + i] = 1.0;
    v.P[static_cast<std::size_t>(i) * n + i] = 1.0;
    v.SSs2[i] = cfg.init_S2;
    v.sum_w[i] = 1e-10;
    v.n_data[i] = 1e-10;
    v.lambda[i] = cfg.init_lambda;
  }
  AppendScanEntries(cfg, sub, c, scan_metric.data());
  sub->rfs.push_back(std::move(f));
}

// one more projection for a field whose residual error keeps falling
void AddProjection(const LwprConfig& cfg, LwprField* f) {
  [[maybe_unused]] AllowMallocHere allow;
  const int n = cfg.n_in;
  const bool diag = cfg.diag_only;
  const int r = f->n_reg;
  const Layout lo = MakeLayout(n, r, diag);
  const Layout ln = MakeLayout(n, r + 1, diag);
  VectorXd data = VectorXd::Zero(ln.total());
  for (int s = 0; s < kNumSections; ++s) {
    data.segment(ln.offset[s], lo.size(s)) = f->data.segment(lo.offset[s], lo.size(s));
  }
  f->data.swap(data);
  f->n_reg = r + 1;
  FieldPtr v = Ptr(f, n, diag);
  if (r < n) {
    v.U[static_cast<std::size_t>(r) * n + r] = 1.0;
    v.P[static_cast<std::size_t>(r) * n + r] = 1.0;
  }
  v.SSs2[r] = cfg.init_S2;
  v.sum_w[r] = 1e-10;
  v.n_data[r] = 0.0;
  v.lambda[r] = cfg.init_lambda;
  f->SSp = 0.0;
}

void RemoveField(const LwprConfig& cfg, LwprSubModel* sub, int k) {
  const std::size_t n = static_cast<std::size_t>(cfg.n_in);
  const std::size_t mk = cfg.diag_only ? n : n * n;
  const std::size_t uk = static_cast<std::size_t>(k);
  const int n_rf = sub->n_rf();
  RemoveBlocked(&sub->centre, cfg.n_in, n_rf, k);
  if (cfg.diag_only) {
    RemoveBlocked(&sub->metric, cfg.n_in, n_rf, k);
  } else {
    sub->metric.erase(sub->metric.begin() + static_cast<long>(uk * mk),
                      sub->metric.begin() + static_cast<long>((uk + 1) * mk));
  }
  sub->rfs.erase(sub->rfs.begin() + k);
}

// trace of a field's D: the measure of narrowness used by pruning
double TraceD(const LwprConfig& cfg, const LwprSubModel& sub, int k) {
  const int n = cfg.n_in;
  double t = 0.0;
  if (cfg.diag_only) {
    const double* d = sub.metric.data() + BlockBase(n, k);
    for (int j = 0; j < n; ++j) t += d[static_cast<std::size_t>(j) * kLanes];
    return t;
  }
  const double* m = sub.metric.data() + static_cast<std::size_t>(k) * n * n;
  for (int i = 0; i < n * n; ++i) t += m[i] * m[i];  // trace(MᵀM) = ‖M‖²_F
  return t;
}

// ---------------------------------------------------------------------------------------------
// the learning of one field

struct RegressionResult {
  double yp;    // prediction after the update, with beta0 (normalised)
  double e_cv;  // last stage's residual before the update
  double e;     // residual after the update, without beta0
};

// elementwise loops over the n_in entries of a field's vectors. The arguments never overlap
// (`__restrict`), which lets the compiler vectorise them; each entry is computed exactly as by
// the scalar expression, so the results do not depend on it.
template <int kN>
[[gnu::always_inline]] inline void Copy(double* __restrict y, const double* __restrict x, int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) y[j] = x[j];
}
// y = a y + b x
template <int kN>
[[gnu::always_inline]] inline void Blend(double* __restrict y, double a, double b,
                                         const double* __restrict x, int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) y[j] = a * y[j] + b * x[j];
}
// y -= x s
template <int kN>
[[gnu::always_inline]] inline void SubScaled(double* __restrict y, const double* __restrict x,
                                             double s, int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) y[j] -= x[j] * s;
}
// y = x s
template <int kN>
[[gnu::always_inline]] inline void Scaled(double* __restrict y, const double* __restrict x,
                                          double s, int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) y[j] = x[j] * s;
}
// Σ a_j b_j as four interleaved partial sums (j mod 4, each in index order) in one vector of
// four doubles (one AVX2 register, or two SSE2 registers), then (p0 + p1) + (p2 + p3) and the
// remaining terms in order: the same order for every n and instruction set, so the specialised
// and generic code agree bit for bit (and for n < 4 it is the plain sum in index order)
template <int kN>
[[gnu::always_inline]] inline double DotN(const double* a, const double* b, int n) {
  if constexpr (kN > 0) n = kN;
  using Lanes4 = double __attribute__((vector_size(4 * sizeof(double))));
  Lanes4 acc = {0.0, 0.0, 0.0, 0.0};
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    Lanes4 x, y;
    std::memcpy(&x, a + j, sizeof x);
    std::memcpy(&y, b + j, sizeof y);
    acc += x * y;
  }
  double s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
  for (; j < n; ++j) s += a[j] * b[j];
  return s;
}

// the weighted means and variances, and the sample centred on the new mean (xmz)
template <int kN>
[[gnu::always_inline]] inline void UpdateMeans(double* __restrict mean, double* __restrict var,
                                               double* __restrict xmz, const double* __restrict x,
                                               double swl, double w, double inv, int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) {
    mean[j] = (swl * mean[j] + w * x[j]) * inv;
    const double d = x[j] - mean[j];
    var[j] = (swl * var[j] + w * d * d) * inv;
    xmz[j] = d;
  }
}
// y = z - x s
template <int kN>
[[gnu::always_inline]] inline void Residual(double* __restrict y, const double* __restrict z,
                                            const double* __restrict x, double s, int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) y[j] = z[j] - x[j] * s;
}
// y = a y + b x and z = y s
template <int kN>
[[gnu::always_inline]] inline void BlendScaled(double* __restrict y, double* __restrict z, double a,
                                               double b, const double* __restrict x, double s,
                                               int n) {
  if constexpr (kN > 0) n = kN;
  for (int j = 0; j < n; ++j) {
    y[j] = a * y[j] + b * x[j];
    z[j] = y[j] * s;
  }
}

// weighted means and the incremental PLS step with sufficient statistics and forgetting
// (kN, kR: n_in and the field's projection count as constants, or 0 for the run-time values)
template <int kN, int kR>
[[gnu::always_inline]] inline RegressionResult UpdateRegression(const LwprConfig& cfg, LwprField* f,
                                                                const FieldPtr& v,
                                                                LwprWorkspace* ws, const double* x,
                                                                double y, double w) {
  const int n = kN > 0 ? kN : cfg.n_in;
  const int r = kR > 0 ? kR : f->n_reg;
  double* xr = ws->dx.data();      // running residual
  double* xres = ws->xres.data();  // column i: the input residual of stage i; column 0: x - mean_x
  double* s = ws->s.data();
  double* e_cv = ws->e_cv.data();
  double* ytarget = ws->ytarget.data();
  // update the weighted means and centre the sample
  const double swl = v.sum_w[0] * v.lambda[0];
  const double inv = 1.0 / (swl + w);
  UpdateMeans<kN>(v.mean_x, v.var_x, xres, x, swl, w, inv, n);
  f->beta0 = (swl * f->beta0 + w * y) * inv;
  const double ymz = y - f->beta0;
  // project with the current U and P, keeping each stage's input residual, and the residual
  // targets at every stage
  double acc = 0.0;
  for (int i = 0; i < r; ++i) {
    const double* xi = xres + static_cast<std::size_t>(i) * n;
    const double* u = v.U + static_cast<std::size_t>(i) * n;
    const double* p = v.P + static_cast<std::size_t>(i) * n;
    const double si = DotN<kN>(u, xi, n);
    if (i + 1 < r) Residual<kN>(xres + static_cast<std::size_t>(i + 1) * n, xi, p, si, n);
    s[i] = si;
    ytarget[i] = i == 0 ? ymz : e_cv[i - 1];
    acc += v.beta[i] * si;
    e_cv[i] = ymz - acc;
  }
  // the projection directions
  bool norms_ok = true;
  double* norms = ws->ps.data();
  for (int i = 0; i < r; ++i) {
    const double lambda_slow = 0.9 + 0.1 * v.lambda[i];
    const double wy = w * ytarget[i];
    double* sxy = v.SXY + static_cast<std::size_t>(i) * n;
    const double* xi = xres + static_cast<std::size_t>(i) * n;
    Blend<kN>(sxy, lambda_slow, wy, xi, n);
    norms[i] = std::sqrt(DotN<kN>(sxy, sxy, n));
    if (!(norms[i] > 1e-12)) norms_ok = false;
  }
  if (norms_ok) {
    for (int i = 0; i < r; ++i) {
      const double inv_norm = 1.0 / norms[i];
      Scaled<kN>(v.U + static_cast<std::size_t>(i) * n, v.SXY + static_cast<std::size_t>(i) * n,
                 inv_norm, n);
    }
  }
  // sufficient statistics, regression and input reduction
  double h_sum = 0.0;
  for (int i = 0; i < r; ++i) {
    const double li = v.lambda[i];
    v.SSs2[i] = li * v.SSs2[i] + w * s[i] * s[i];
    v.SSYres[i] = li * v.SSYres[i] + w * ytarget[i] * s[i];
    const double inv_ss2 = InvSs2(v.SSs2[i]);
    v.beta[i] = v.SSYres[i] * inv_ss2;
    const double ws_i = w * s[i];
    double* ssx = v.SSX + static_cast<std::size_t>(i) * n;
    const double* xi = xres + static_cast<std::size_t>(i) * n;
    BlendScaled<kN>(ssx, v.P + static_cast<std::size_t>(i) * n, li, ws_i, xi, inv_ss2, n);
    h_sum += s[i] * s[i] * inv_ss2;
  }
  f->SSp = v.lambda[r - 1] * f->SSp + w * w * h_sum;
  // the projections and prediction after the update
  double yp = 0.0;
  for (int i = 0; i < r; ++i) {
    const double* xi = i == 0 ? xres : xr;
    const double si = DotN<kN>(v.U + static_cast<std::size_t>(i) * n, xi, n);
    if (i + 1 < r) {
      if (i == 0) {
        Residual<kN>(xr, xres, v.P, si, n);
      } else {
        SubScaled<kN>(xr, v.P + static_cast<std::size_t>(i) * n, si, n);
      }
    }
    v.s[i] = si;
  }
  if (v.n_data[r - 1] <= 2.0 * n) v.s[r - 1] = 0.0;  // a new projection does not predict yet
  for (int i = 0; i < r; ++i) yp += v.beta[i] * v.s[i];
  RegressionResult out;
  out.e = ymz - yp;
  out.yp = yp + f->beta0;
  // error statistics once the forgetting has settled
  if (v.n_data[0] * (1.0 - v.lambda[0]) > 0.1) {
    for (int i = 0; i < r; ++i)
      v.sum_e_cv2[i] = v.lambda[i] * v.sum_e_cv2[i] + w * e_cv[i] * e_cv[i];
    f->sum_e2 = f->sum_e2 * v.lambda[r - 1] + w * out.e * out.e;
  }
  out.e_cv = e_cv[r - 1];
  if (v.n_data[0] > 2.0 * n) f->trustworthy = true;
  return out;
}

// the gradient step on M's diagonal without meta learning: the same arithmetic as the `step`
// of UpdateDistanceMetric (a step above `limit` halves the rate and is dropped)
template <int kN>
[[gnu::always_inline]] inline void DiagMetricStep(double* __restrict m, double* __restrict alpha,
                                                  const double* __restrict dx,
                                                  const double* __restrict d, double dwdq,
                                                  double dJ1dw, double w_over_W, double penalty4,
                                                  double tm, double limit, int n) {
  if constexpr (kN > 0) n = kN;
  // two entries at a time in Lanes registers (the compiler does not vectorise the selects)
  const auto load = [](const double* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    return v;
  };
  const auto store = [](double* p, Lanes v) { std::memcpy(p, &v, sizeof v); };
  const Lanes two = {2.0, 2.0}, half = {0.5, 0.5}, zero = {0.0, 0.0};
  const Lanes dwdq2 = {dwdq, dwdq}, dJ1dw2 = {dJ1dw, dJ1dw}, wW2 = {w_over_W, w_over_W};
  const Lanes pen2 = {penalty4, penalty4}, tm2 = {tm, tm}, limit2 = {limit, limit};
  int j = 0;
  for (; j + 2 <= n; j += 2) {
    const Lanes mj = load(m + j), aj = load(alpha + j), dxj = load(dx + j);
    const Lanes dx2 = dxj * dxj;
    const Lanes dq = two * mj * dx2;
    const Lanes dJ2dM = pen2 * mj * load(d + j);
    const Lanes dwdM = dwdq2 * dq;
    const Lanes dJdM = dwdM * dJ1dw2 + wW2 * dJ2dM;
    const Lanes delta = aj * dJdM * tm2;
    const auto too_large = delta > limit2;
    store(alpha + j, too_large ? aj * half : aj);
    store(m + j, mj - (too_large ? zero : delta));
  }
  for (; j < n; ++j) {
    const double dx2 = dx[j] * dx[j];
    const double dq = 2.0 * m[j] * dx2;
    const double dJ2dM = penalty4 * m[j] * d[j];
    const double dwdM = dwdq * dq;
    const double dJdM = dwdM * dJ1dw + w_over_W * dJ2dM;
    const double delta = alpha[j] * dJdM * tm;
    const bool too_large = delta > limit;
    alpha[j] = too_large ? alpha[j] * 0.5 : alpha[j];
    m[j] -= too_large ? 0.0 : delta;
  }
}

// gradient descent on the penalised leave-one-out cost, with optional meta learning
template <int kN, int kR, bool kDiag>
[[gnu::always_inline]] inline void UpdateDistanceMetric(const LwprConfig& cfg, LwprSubModel* sub,
                                                        int k, LwprField* f, const FieldPtr& v,
                                                        LwprWorkspace* ws, double w, double dwdq,
                                                        double ddwdqdq, double e_cv, double e) {
  const int n = kN > 0 ? kN : cfg.n_in;
  const int r = kR > 0 ? kR : f->n_reg;
  constexpr bool diag = kDiag;
  // which projections have seen enough data to contribute to the derivative
  if (!DerivativeOk(v.n_data[0], v.lambda[0])) return;
  double* ps = ws->ps.data();
  double h = 0.0;
  for (int i = 0; i < r; ++i) {
    ps[i] = DerivativeOk(v.n_data[i], v.lambda[i]) ? v.s[i] * InvSs2(v.SSs2[i]) : 0.0;
    h += w * v.s[i] * ps[i];
  }
  const double e2 = e * e;
  const double e_cv2 = e_cv * e_cv;
  const double W = v.sum_w[0] * v.lambda[0] + w;
  const double E = v.sum_e_cv2[r - 1];
  const double ratio = f->sum_e2 / (E + 1e-10);
  const double tm = std::min(1.0, ratio * ratio * ratio * ratio);
  // dJ1/dw
  double pse_h = 0.0, ps2_r = 0.0, s_pse = 0.0;
  for (int i = 0; i < r; ++i) {
    pse_h += ps[i] * e * v.H[i];
    ps2_r += ps[i] * ps[i] * v.r_[i];
    s_pse += v.s[i] * ps[i] * e;
  }
  const double dJ1dw = -E / (W * W) + (e_cv2 - 2.0 * pse_h - 2.0 * ps2_r) / W;
  double dJ1J1dwdw = 0.0;
  if (cfg.meta) {
    double sum_h1 = 0.0;
    for (int i = 0; i < r; ++i) sum_h1 += (-ps[i] * e / W - 2.0 * ps[i] * s_pse) * v.H[i];
    dJ1J1dwdw = -e_cv2 / (W * W) - 2.0 / W * sum_h1 + 2.0 / W * e2 * h / w -
                (e_cv2 - 2.0 * pse_h) / (W * W) + E / (W * W * W);
  }
  const double penalty = cfg.penalty / n;
  const double w_over_W = w / W;
  const double* c = sub->centre.data() + BlockBase(n, k);  // entry j at c[j kLanes]
  double* dx = ws->dx.data();
  const double* xn = ws->xn.data();
  if constexpr (!diag) {
    for (int j = 0; j < n; ++j, c += kLanes) dx[j] = xn[j] - *c;
  }
  // one free entry of M: its derivatives, the meta step on its rate, and the gradient step
  // (halving the rate instead when the step would be too large)
  const auto step = [&](double* m_entry, double* alpha, double* b, double* hm, double dq,
                        double dJ2dM, double ddJ2dMdM, double ddwdMdM, double max_m) {
    const double dwdM = dwdq * dq;
    const double dJdM = dwdM * dJ1dw + w_over_W * dJ2dM;
    if (cfg.meta) {
      const double dJJ = ddwdMdM * dJ1dw + dwdM * dwdM * dJ1J1dwdw + w_over_W * ddJ2dMdM;
      const double aux = std::clamp(cfg.meta_rate * tm * dJdM * *hm, -0.1, 0.1);
      *b = std::clamp(*b - aux, -10.0, 10.0);
      *alpha = std::exp(*b);
      const double aux2 = std::max(0.0, 1.0 - *alpha * dJJ * tm);
      *hm = *hm * aux2 - *alpha * dJdM * tm;
    }
    double delta = *alpha * dJdM * tm;
    if (delta > 0.1 * max_m) {
      *alpha *= 0.5;
      delta = 0.0;
    }
    *m_entry -= delta;
  };
  if constexpr (diag) {
    // D = diag(M_jj²): the scan metric holds D (blocked), the field M's diagonal
    double* d_scan = sub->metric.data() + BlockBase(n, k);  // entry j at d_scan[j kLanes]
    double* d = ws->row_sq.data();                          // D's diagonal, contiguous
    {
      const double* p = d_scan;
      for (int j = 0; j < n; ++j, p += kLanes, c += kLanes) {
        dx[j] = xn[j] - *c;
        d[j] = *p;
      }
    }
    double* mdiag = v.fmetric;
    // max |M_jj| (exact in any order: two running maxima, so that it vectorises)
    double max_a = 0.0, max_b = 0.0;
    int j0 = 0;
    for (; j0 + 2 <= n; j0 += 2) {
      max_a = std::max(max_a, std::abs(mdiag[j0]));
      max_b = std::max(max_b, std::abs(mdiag[j0 + 1]));
    }
    if (j0 < n) max_a = std::max(max_a, std::abs(mdiag[j0]));
    const double max_m = std::max(max_a, max_b);
    if (cfg.meta) {
      for (int j = 0; j < n; ++j) {
        const double dx2 = dx[j] * dx[j];
        const double dq = 2.0 * mdiag[j] * dx2;
        const double dJ2dM = 4.0 * penalty * mdiag[j] * d[j];
        const double ddJ2 = 2.0 * penalty * (2.0 * d[j] + 4.0 * mdiag[j] * mdiag[j]);
        const double ddw = ddwdqdq * dq * dq + 2.0 * dwdq * dx2;
        step(&mdiag[j], &v.alpha[j], &v.b[j], &v.hm[j], dq, dJ2dM, ddJ2, ddw, max_m);
      }
    } else {
      // the step above without meta learning, branch-free so that it vectorises
      DiagMetricStep<kN>(mdiag, v.alpha, dx, d, dwdq, dJ1dw, w_over_W, 4.0 * penalty, tm,
                         0.1 * max_m, n);
    }
    {
      double* p = d_scan;
      for (int j = 0; j < n; ++j, p += kLanes) *p = mdiag[j] * mdiag[j];
    }
  } else {
    // full D: the scan metric holds M (upper triangular, row-major), the field D
    double* M = sub->metric.data() + static_cast<std::size_t>(k) * n * n;
    double* D = v.fmetric;
    double* mdx = ws->mdx.data();
    double* md = ws->md.data();  // M D, column-major
    double* row_sq = ws->row_sq.data();
    double max_m = 0.0;
    for (int i = 0; i < n; ++i) {
      const double* row = M + static_cast<std::size_t>(i) * n;
      double v_i = 0.0, sq = 0.0;
      for (int j = i; j < n; ++j) {
        v_i += row[j] * dx[j];
        sq += row[j] * row[j];
        max_m = std::max(max_m, std::abs(row[j]));
      }
      mdx[i] = v_i;
      row_sq[i] = sq;
    }
    for (int col = 0; col < n; ++col) {
      for (int row = 0; row <= col; ++row) {
        const double* mrow = M + static_cast<std::size_t>(row) * n;
        const double* dcol = D + static_cast<std::size_t>(col) * n;
        double acc = 0.0;
        for (int i = row; i < n; ++i) acc += mrow[i] * dcol[i];
        md[static_cast<std::size_t>(col) * n + row] = acc;
      }
    }
    for (int col = 0; col < n; ++col) {
      for (int row = 0; row <= col; ++row) {
        const std::size_t e_idx = static_cast<std::size_t>(col) * n + row;  // alpha, b, h
        double* m_entry = M + static_cast<std::size_t>(row) * n + col;
        const double dq = 2.0 * mdx[row] * dx[col];
        const double dJ2dM = 4.0 * penalty * md[e_idx];
        double ddJ2 = 0.0, ddw = 0.0;
        if (cfg.meta) {
          const double sum_aux1 = 2.0 * row_sq[row] + 2.0 * *m_entry * *m_entry;
          ddJ2 = 2.0 * penalty * (2.0 * D[static_cast<std::size_t>(col) * n + col] + sum_aux1);
          ddw = ddwdqdq * dq * dq + 2.0 * dwdq * dx[col] * dx[col];
        }
        step(m_entry, &v.alpha[e_idx], &v.b[e_idx], &v.hm[e_idx], dq, dJ2dM, ddJ2, ddw, max_m);
      }
    }
    // D = MᵀM
    for (int a = 0; a < n; ++a) {
      for (int bb = a; bb < n; ++bb) {
        double acc = 0.0;
        for (int i = 0; i <= a; ++i)
          acc += M[static_cast<std::size_t>(i) * n + a] * M[static_cast<std::size_t>(i) * n + bb];
        D[static_cast<std::size_t>(bb) * n + a] = acc;
        D[static_cast<std::size_t>(a) * n + bb] = acc;
      }
    }
  }
  // traces of the leave-one-out statistics, guarded against h -> 1
  const double one_minus_h = 1.0 - h;
  if (one_minus_h > kTinyOneMinusH) {
    const double a1 = w / one_minus_h * e_cv * tm;
    const double a2 = w * w * e_cv2 / one_minus_h * tm;
    for (int i = 0; i < r; ++i) {
      if (!DerivativeOk(v.n_data[i], v.lambda[i])) continue;
      v.H[i] = v.lambda[i] * v.H[i] + a1 * v.s[i];
      v.r_[i] = v.lambda[i] * v.r_[i] + a2 * v.s[i] * v.s[i];
    }
  }
}

// adds a projection when the last one reduced the residual error enough
void CheckAddProjection(const LwprConfig& cfg, LwprField* f, const FieldPtr& v) {
  const int r = f->n_reg;
  if (r >= cfg.effective_max_reg() || r < 2) return;
  const double mse_r = v.sum_e_cv2[r - 1] / v.sum_w[r - 1] + 1e-10;
  const double mse_r1 = v.sum_e_cv2[r - 2] / v.sum_w[r - 2] + 1e-10;
  if (mse_r / mse_r1 < cfg.add_threshold && v.n_data[r - 1] / v.n_data[0] > 0.99 &&
      v.n_data[r - 1] * (1.0 - v.lambda[r - 1]) > 0.5) {
    AddProjection(cfg, f);
  }
}

// the learning of one active field: regression, distance metric, a new projection if due, and
// the forgetting statistics. Adds the field's weighted prediction to *yp and *sum_w when it is
// trustworthy.
template <int kN, int kR, bool kDiag>
void UpdateField(const LwprConfig& cfg, LwprSubModel* sub, LwprWorkspace* ws, const LwprActive& a,
                 double y, double* yp, double* sum_w) {
  const int n = kN > 0 ? kN : cfg.n_in;
  LwprField* f = &sub->rfs[static_cast<std::size_t>(a.index)];
  const FieldPtr v(f->data.data(), n, kR > 0 ? kR : f->n_reg, kDiag);
  double dwdq, ddwdqdq;
  KernelDerivs(cfg.kernel, a.w, a.q, &dwdq, &ddwdqdq);
  const RegressionResult reg = UpdateRegression<kN, kR>(cfg, f, v, ws, ws->xn.data(), y, a.w);
  if (f->trustworthy) {
    *yp += a.w * reg.yp;
    *sum_w += a.w;
  }
  if (cfg.update_D) {
    UpdateDistanceMetric<kN, kR, kDiag>(cfg, sub, a.index, f, v, ws, a.w, dwdq, ddwdqdq, reg.e_cv,
                                        reg.e);
  }
  const double tau = cfg.tau_lambda;
  const double lambda_inf = cfg.final_lambda * (1.0 - cfg.tau_lambda);
  const auto forget = [&](const FieldPtr& fv, int r) {
    for (int i = 0; i < r; ++i) {
      const double li = fv.lambda[i];
      fv.sum_w[i] = fv.sum_w[i] * li + a.w;
      fv.n_data[i] = fv.n_data[i] * li + 1.0;
      fv.lambda[i] = tau * li + lambda_inf;
    }
  };
  const int r_before = f->n_reg;
  CheckAddProjection(cfg, f, v);
  if (f->n_reg == r_before) {
    forget(v, kR > 0 ? kR : r_before);
  } else {
    // adding a projection moved the field's buffer: take a fresh view
    forget(Ptr(f, n, kDiag), f->n_reg);
  }
}

// UpdateField with the projection count as a constant for the common counts (1 to 3)
template <int kN, bool kDiag>
void UpdateActiveField(const LwprConfig& cfg, LwprSubModel* sub, LwprWorkspace* ws,
                       const LwprActive& a, double y, double* yp, double* sum_w) {
  if constexpr (kN > 0) {
    const int r = sub->rfs[static_cast<std::size_t>(a.index)].n_reg;
    if (r == 1) return UpdateField<kN, 1, kDiag>(cfg, sub, ws, a, y, yp, sum_w);
    if constexpr (kN >= 2) {
      if (r == 2) return UpdateField<kN, 2, kDiag>(cfg, sub, ws, a, y, yp, sum_w);
    }
    if constexpr (kN >= 3) {
      if (r == 3) return UpdateField<kN, 3, kDiag>(cfg, sub, ws, a, y, yp, sum_w);
    }
  }
  UpdateField<kN, 0, kDiag>(cfg, sub, ws, a, y, yp, sum_w);
}

// one output: scan, update the active fields, then add or prune
template <int kN, bool kDiag>
void UpdateOutput(const LwprConfig& cfg, LwprSubModel* sub, LwprWorkspace* ws, int out) {
  const int n = kN > 0 ? kN : cfg.n_in;
  constexpr bool diag = kDiag;
  const double* x = ws->xn.data();
  const double y = ws->yn(out);
  if (sub->n_rf() == 0) {
    AddField(cfg, sub, x, y, -1);
    ws->yp(out) = 0.0;
    ws->max_w(out) = 0.0;
    return;
  }
  Scan<kN>(cfg, *sub, ws, kN > 0);
  int best = -1, second = -1;
  double best_w = 0.0, second_w = 0.0;
  double yp = 0.0, sum_w = 0.0;
  for (const LwprActive& a : ws->active) {
    // the two largest activations
    if (a.w > best_w) {
      second = best;
      second_w = best_w;
      best = a.index;
      best_w = a.w;
    } else if (a.w > second_w) {
      second = a.index;
      second_w = a.w;
    }
    UpdateActiveField<kN, kDiag>(cfg, sub, ws, a, y, &yp, &sum_w);
  }
  // a new field where no field is active enough
  if (best_w <= cfg.w_gen) {
    if (sub->n_rf() < cfg.max_fields) {
      const bool use_template = best >= 0 && best_w > 0.1 * cfg.w_gen &&
                                sub->rfs[static_cast<std::size_t>(best)].trustworthy;
      AddField(cfg, sub, x, y, use_template ? best : -1);
    } else {
      ++sub->n_capped;
    }
  }
  // prune the narrower of two fields that overlap too much
  if (second >= 0 && second_w > cfg.w_prune) {
    const double t_best = TraceD(cfg, *sub, best);
    const double t_second = TraceD(cfg, *sub, second);
    int victim = t_second > t_best ? second : best;
    if (t_second == t_best) {
      // equal width: drop the one with less data
      const double nb = Ptr(sub->rfs[static_cast<std::size_t>(best)], n, diag).n_data[0];
      const double ns = Ptr(sub->rfs[static_cast<std::size_t>(second)], n, diag).n_data[0];
      victim = ns <= nb ? second : best;
    }
    RemoveField(cfg, sub, victim);
    ++sub->n_pruned;
  }
  ws->yp(out) = sum_w > 0.0 ? yp / sum_w : 0.0;
  ws->max_w(out) = best_w;
}

#if defined(ADB_LEARN_AVX2)
// UpdateOutput<kN, true> compiled for AVX2 with everything it calls inlined into it, for CPUs
// that have it (kHaveAvx2): the per-field loops run on four doubles at a time. AVX2 without
// FMA rounds every operation as the baseline code does, so the model is the same bit for bit
// (the compiler vectorises only elementwise loops; the sums keep their order).
template <int kN>
[[gnu::target("avx2"), gnu::flatten]] void UpdateOutputDiagAvx2(const LwprConfig& cfg,
                                                                LwprSubModel* sub,
                                                                LwprWorkspace* ws, int out) {
  UpdateOutput<kN, true>(cfg, sub, ws, out);
}
#endif

// one output's prediction in normalised units
template <int kN>
void PredictOutput(const LwprModel& model, const LwprSubModel& sub, LwprWorkspace* ws,
                   bool want_conf, double* yp_out, double* conf_out) {
  const LwprConfig& cfg = model.config;
  const int n = kN > 0 ? kN : cfg.n_in;
  const double* x = ws->xn.data();
  Scan<kN>(cfg, sub, ws, kN > 0);
  double* xr = ws->xmz.data();
  double sw = 0.0, swy = 0.0, swyy = 0.0, swv = 0.0;
  for (const LwprActive& a : ws->active) {
    const LwprField& f = sub.rfs[static_cast<std::size_t>(a.index)];
    if (!f.trustworthy) continue;
    const int r = f.n_reg;
    const ConstFieldPtr v = Ptr(f, n, cfg.diag_only);
    // project the centred input
    for (int j = 0; j < n; ++j) xr[j] = x[j] - v.mean_x[j];
    double yi = f.beta0, h = 0.0;
    for (int i = 0; i < r; ++i) {
      double s = DotN<kN>(v.U + static_cast<std::size_t>(i) * n, xr, n);
      if (i + 1 < r) {
        const double* p = v.P + static_cast<std::size_t>(i) * n;
        for (int j = 0; j < n; ++j) xr[j] -= p[j] * s;
      } else if (v.n_data[r - 1] <= 2.0 * n) {
        s = 0.0;
      }
      yi += v.beta[i] * s;
      h += s * s * InvSs2(v.SSs2[i]);
    }
    sw += a.w;
    swy += a.w * yi;
    if (want_conf) {
      const double dof = std::max(v.sum_w[r - 1] - f.SSp, kTinyDof);
      swv += a.w * (v.sum_e_cv2[r - 1] / dof) * (1.0 + a.w * h);
      swyy += a.w * yi * yi;
    }
  }
  if (sw > 0.0) {
    const double yp = swy / sw;
    *yp_out = yp;
    if (want_conf) *conf_out = std::sqrt(std::max(0.0, (swv + swyy - sw * yp * yp) / sw));
  } else {
    *yp_out = 0.0;
    if (want_conf) *conf_out = std::numeric_limits<double>::infinity();
  }
}

#if defined(ADB_LEARN_AVX2)
// PredictOutput<kN> compiled for AVX2 (without FMA) with everything it calls inlined into it,
// as UpdateOutputDiagAvx2: the same predictions bit for bit
template <int kN>
[[gnu::target("avx2"), gnu::flatten]] void PredictOutputAvx2(const LwprModel& model,
                                                             const LwprSubModel& sub,
                                                             LwprWorkspace* ws, bool want_conf,
                                                             double* yp_out, double* conf_out) {
  PredictOutput<kN>(model, sub, ws, want_conf, yp_out, conf_out);
}
#endif

void CheckStructure(const LwprConfig& a, const LwprConfig& b) {
  bool same = a.n_in == b.n_in && a.n_out == b.n_out && a.diag_only == b.diag_only &&
              a.kernel == b.kernel && a.w_cutoff == b.w_cutoff &&
              a.norm_in.size() == b.norm_in.size() && a.norm_out.size() == b.norm_out.size();
  for (Index j = 0; same && j < a.norm_in.size(); ++j) same = a.norm_in(j) == b.norm_in(j);
  for (Index k = 0; same && k < a.norm_out.size(); ++k) same = a.norm_out(k) == b.norm_out(k);
  ADB_THROW_UNLESS_MSG(same,
                       "LWPR Update: the config's structural part (n_in, n_out, diag_only, "
                       "kernel, w_cutoff, norm_in, norm_out) differs from the model's");
}

// the first non-finite entry as text, or empty
std::string FirstNonFinite(const Eigen::Ref<const VectorXd>& v, const char* name) {
  for (Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i)))
      return std::string(name) + "[" + std::to_string(i) + "] = " + std::to_string(v(i));
  }
  return {};
}

// one output's prediction in normalised units; `specialise`: compile-time input dimensions for
// the common cases (so the small loops unroll), else the generic code for every size
void PredictImpl(const LwprModel& model, LwprWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
                 Eigen::Ref<VectorXd> y, double* conf, bool specialise) {
  ADB_DEMAND(ws->n_in() == model.n_in() && ws->n_out() == model.n_out());
  ADB_CHECK_SIZE(x.size(), model.n_in());
  ADB_CHECK_SIZE(y.size(), model.n_out());
  const LwprConfig& cfg = model.config;
  ws->xn = x.cwiseQuotient(cfg.norm_in);
  const int n_special = specialise ? cfg.n_in : 0;
  for (int out = 0; out < model.n_out(); ++out) {
    double yp = 0.0, c = 0.0;
    const LwprSubModel& sub = model.sub[static_cast<std::size_t>(out)];
    const bool want = conf != nullptr;
    switch (n_special) {
      case 1:
        PredictOutput<1>(model, sub, ws, want, &yp, &c);
        break;
      case 2:
        PredictOutput<2>(model, sub, ws, want, &yp, &c);
        break;
      case 3:
        PredictOutput<3>(model, sub, ws, want, &yp, &c);
        break;
      case 9:
#if defined(ADB_LEARN_AVX2)
        if (kHaveAvx2 && cfg.diag_only) {
          PredictOutputAvx2<9>(model, sub, ws, want, &yp, &c);
          break;
        }
#endif
        PredictOutput<9>(model, sub, ws, want, &yp, &c);
        break;
      case 21:
#if defined(ADB_LEARN_AVX2)
        if (kHaveAvx2 && cfg.diag_only) {
          PredictOutputAvx2<21>(model, sub, ws, want, &yp, &c);
          break;
        }
#endif
        PredictOutput<21>(model, sub, ws, want, &yp, &c);
        break;
      default:
        PredictOutput<0>(model, sub, ws, want, &yp, &c);
        break;
    }
    y(out) = yp * cfg.norm_out(out);
    if (conf != nullptr) conf[out] = c * cfg.norm_out(out);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

LwprModel::LwprModel(const LwprConfig& c) : config(c) {
  ValidateLwprConfig(c);
  sub.resize(static_cast<std::size_t>(c.n_out));
  mean_x = VectorXd::Zero(c.n_in);
  var_x = VectorXd::Zero(c.n_in);
}

LwprWorkspace::LwprWorkspace(const LwprModel& model) {
  const LwprConfig& c = model.config;
  const int n = c.n_in;
  const int r = c.effective_max_reg();
  yp = VectorXd::Zero(c.n_out);
  max_w = VectorXd::Zero(c.n_out);
  xn = VectorXd::Zero(n);
  yn = VectorXd::Zero(c.n_out);
  dx = VectorXd::Zero(n);
  xmz = VectorXd::Zero(n);
  mdx = VectorXd::Zero(n);
  xres = MatrixXd::Zero(n, r);
  s = VectorXd::Zero(r);
  e_cv = VectorXd::Zero(r);
  ytarget = VectorXd::Zero(r);
  ps = VectorXd::Zero(r);
  md = MatrixXd::Zero(c.diag_only ? 0 : n, c.diag_only ? 0 : n);
  row_sq = VectorXd::Zero(n);
  x_lanes = VectorXd::Zero(2 * n);
  scan_index.resize(static_cast<std::size_t>(c.max_fields));
  scan_q = VectorXd::Zero(c.max_fields);
  active.reserve(static_cast<std::size_t>(c.max_fields) + 1);
}

namespace {

// Update; `specialise`: compile-time input dimensions (and, inside, projection counts) for the
// common cases, so the small loops unroll; else the generic code for every size
bool UpdateImpl(const LwprConfig& config, LwprModel* model, LwprWorkspace* ws,
                const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& y,
                bool specialise) {
  ADB_DEMAND(model != nullptr && ws != nullptr);
  ADB_DEMAND(ws->n_in() == model->n_in() && ws->n_out() == model->n_out());
  ADB_CHECK_SIZE(x.size(), model->n_in());
  ADB_CHECK_SIZE(y.size(), model->n_out());
  CheckStructure(config, model->config);
  // reject non-finite samples before anything changes
  const int n = model->n_in();
  const int n_out = model->n_out();
  bool finite = true;
  for (int j = 0; j < n; ++j) finite = finite && std::isfinite(x(j));
  for (int k = 0; k < n_out; ++k) finite = finite && std::isfinite(y(k));
  if (!finite) {
    if (config.nonfinite == LwprNonFinite::kSkip) {
      ++model->n_rejected;
      return false;
    }
    std::string what = FirstNonFinite(x, "x");
    if (what.empty()) what = FirstNonFinite(y, "y");
    throw std::invalid_argument("LWPR Update: non-finite sample rejected (" + what +
                                "); the model is unchanged");
  }
  // running statistics of the raw inputs, then the normalised sample
  const double nd = static_cast<double>(model->n_data);
  const double inv_n1 = 1.0 / (nd + 1.0);
  double* mean_x = model->mean_x.data();
  double* var_x = model->var_x.data();
  const double* norm_in = config.norm_in.data();
  for (int j = 0; j < n; ++j) {
    mean_x[j] = (mean_x[j] * nd + x(j)) * inv_n1;
    const double d = x(j) - mean_x[j];
    var_x[j] = (var_x[j] * nd + d * d) * inv_n1;
    ws->xn(j) = x(j) / norm_in[j];
  }
  for (int k = 0; k < n_out; ++k) ws->yn(k) = y(k) / config.norm_out(k);
  ++model->n_data;
  for (int out = 0; out < model->n_out(); ++out) {
    LwprSubModel* sub = &model->sub[static_cast<std::size_t>(out)];
    const int n_special = specialise ? config.n_in : 0;
    if (config.diag_only) {
      switch (n_special) {
        case 1:
          UpdateOutput<1, true>(config, sub, ws, out);
          break;
        case 2:
          UpdateOutput<2, true>(config, sub, ws, out);
          break;
        case 3:
          UpdateOutput<3, true>(config, sub, ws, out);
          break;
        case 9:
#if defined(ADB_LEARN_AVX2)
          if (kHaveAvx2) {
            UpdateOutputDiagAvx2<9>(config, sub, ws, out);
            break;
          }
#endif
          UpdateOutput<9, true>(config, sub, ws, out);
          break;
        case 21:
#if defined(ADB_LEARN_AVX2)
          if (kHaveAvx2) {
            UpdateOutputDiagAvx2<21>(config, sub, ws, out);
            break;
          }
#endif
          UpdateOutput<21, true>(config, sub, ws, out);
          break;
        default:
          UpdateOutput<0, true>(config, sub, ws, out);
          break;
      }
    } else {
      switch (n_special) {
        case 1:
          UpdateOutput<1, false>(config, sub, ws, out);
          break;
        case 2:
          UpdateOutput<2, false>(config, sub, ws, out);
          break;
        case 3:
          UpdateOutput<3, false>(config, sub, ws, out);
          break;
        case 9:
          UpdateOutput<9, false>(config, sub, ws, out);
          break;
        case 21:
          UpdateOutput<21, false>(config, sub, ws, out);
          break;
        default:
          UpdateOutput<0, false>(config, sub, ws, out);
          break;
      }
    }
    ws->yp(out) *= config.norm_out(out);
  }
  return true;
}

}  // namespace

bool Update(const LwprConfig& config, LwprModel* model, LwprWorkspace* ws,
            const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& y) {
  return UpdateImpl(config, model, ws, x, y, true);
}

void Predict(const LwprModel& model, LwprWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
             Eigen::Ref<VectorXd> y) {
  PredictImpl(model, ws, x, y, nullptr, true);
}

void Predict(const LwprModel& model, LwprWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
             Eigen::Ref<VectorXd> y, Eigen::Ref<VectorXd> conf) {
  ADB_CHECK_SIZE(conf.size(), model.n_out());
  PredictImpl(model, ws, x, y, conf.data(), true);
}

namespace internal {

bool HaveScanDiagAvx2() { return kHaveAvx2; }

bool UpdateGeneric(const LwprConfig& config, LwprModel* model, LwprWorkspace* ws,
                   const Eigen::Ref<const VectorXd>& x, const Eigen::Ref<const VectorXd>& y) {
  return UpdateImpl(config, model, ws, x, y, false);
}

void PredictGeneric(const LwprModel& model, LwprWorkspace* ws, const Eigen::Ref<const VectorXd>& x,
                    Eigen::Ref<VectorXd> y, Eigen::Ref<VectorXd> conf) {
  ADB_CHECK_SIZE(conf.size(), model.n_out());
  PredictImpl(model, ws, x, y, conf.data(), false);
}

}  // namespace internal

// ---------------------------------------------------------------------------------------------
// JSON

namespace {

using nlohmann::json;

json ArrayOf(const double* p, Index n) {
  json a = json::array();
  for (Index i = 0; i < n; ++i) a.push_back(p[i]);
  return a;
}

// reads an array of exactly n finite numbers into p
void ReadArray(const json& j, const std::string& file, const std::string& key, double* p, Index n) {
  if (!j.is_array() || static_cast<Index>(j.size()) != n) {
    throw ConfigError(file, key, "must be an array of " + std::to_string(n) + " numbers");
  }
  for (Index i = 0; i < n; ++i) {
    const json& v = j[static_cast<std::size_t>(i)];
    if (!v.is_number())
      throw ConfigError(file, key + "[" + std::to_string(i) + "]", "must be a number");
    p[i] = v.get<double>();
    if (!std::isfinite(p[i])) {
      throw ConfigError(file, key + "[" + std::to_string(i) + "]", "must be finite");
    }
  }
}

const json& Need(const json& j, const char* k, const std::string& file, const std::string& path) {
  if (!j.is_object() || !j.contains(k))
    throw ConfigError(file, path, std::string("missing key \"") + k + "\"");
  return j.at(k);
}

}  // namespace

json LwprModelToJson(const LwprModel& model) {
  const LwprConfig& c = model.config;
  const int n = c.n_in;
  const std::size_t mk =
      c.diag_only ? static_cast<std::size_t>(n) : static_cast<std::size_t>(n) * n;
  json j;
  j["format"] = "adaptbench-lwpr";
  j["format_version"] = kLwprFormatVersion;
  j["config"] = LwprConfigToJson(c);
  j["n_data"] = model.n_data;
  j["n_rejected"] = model.n_rejected;
  j["mean_x"] = ArrayOf(model.mean_x.data(), n);
  j["var_x"] = ArrayOf(model.var_x.data(), n);
  json outs = json::array();
  for (const LwprSubModel& sub : model.sub) {
    json o;
    o["n_pruned"] = sub.n_pruned;
    o["n_capped"] = sub.n_capped;
    json fields = json::array();
    for (int k = 0; k < sub.n_rf(); ++k) {
      const LwprField& f = sub.rfs[static_cast<std::size_t>(k)];
      const Layout l = MakeLayout(n, f.n_reg, c.diag_only);
      json jf;
      jf["n_reg"] = f.n_reg;
      jf["trustworthy"] = f.trustworthy;
      jf["beta0"] = f.beta0;
      jf["sum_e2"] = f.sum_e2;
      jf["SSp"] = f.SSp;
      std::vector<double> scan(std::max<std::size_t>(mk, static_cast<std::size_t>(n)));
      GatherBlocked(sub.centre, n, k, scan.data());
      jf["centre"] = ArrayOf(scan.data(), n);
      if (c.diag_only) {
        GatherBlocked(sub.metric, n, k, scan.data());
        jf["metric_scan"] = ArrayOf(scan.data(), n);
      } else {
        jf["metric_scan"] =
            ArrayOf(sub.metric.data() + static_cast<std::size_t>(k) * mk, static_cast<Index>(mk));
      }
      for (int s = 0; s < kNumSections; ++s) {
        jf[kSectionNames[s]] = ArrayOf(f.data.data() + l.offset[s], l.size(s));
      }
      fields.push_back(std::move(jf));
    }
    o["fields"] = std::move(fields);
    outs.push_back(std::move(o));
  }
  j["outputs"] = std::move(outs);
  return j;
}

static LwprModel LwprModelFromJsonImpl(const json& j, const std::string& file);

LwprModel LwprModelFromJson(const json& j, const std::string& file) {
  // wrong JSON types deep inside are bad input too
  try {
    return LwprModelFromJsonImpl(j, file);
  } catch (const json::exception& e) {
    throw ConfigError(file, "", std::string("malformed LWPR model: ") + e.what());
  }
}

static LwprModel LwprModelFromJsonImpl(const json& j, const std::string& file) {
  if (!j.is_object()) throw ConfigError(file, "", "an LWPR model must be a JSON object");
  if (Need(j, "format", file, "") != "adaptbench-lwpr") {
    throw ConfigError(file, "format", "must be \"adaptbench-lwpr\"");
  }
  const json& ver = Need(j, "format_version", file, "");
  if (!ver.is_number_integer() || ver.get<int>() != kLwprFormatVersion) {
    throw ConfigError(file, "format_version",
                      "unsupported version " + ver.dump() + "; this build reads " +
                          std::to_string(kLwprFormatVersion));
  }
  const json& jc = Need(j, "config", file, "");
  const json& jn_in = Need(jc, "n_in", file, "config");
  const json& jn_out = Need(jc, "n_out", file, "config");
  if (!jn_in.is_number_integer() || !jn_out.is_number_integer()) {
    throw ConfigError(file, "config", "n_in and n_out must be integers");
  }
  LwprModel model(ParseLwprConfig(jc, jn_in.get<int>(), jn_out.get<int>(), file, "config"));
  const LwprConfig& c = model.config;
  const int n = c.n_in;
  const Index mk = c.diag_only ? n : static_cast<Index>(n) * n;
  const json& jnd = Need(j, "n_data", file, "");
  const json& jnr = Need(j, "n_rejected", file, "");
  if (!jnd.is_number_integer() || !jnr.is_number_integer()) {
    throw ConfigError(file, "n_data", "n_data and n_rejected must be integers");
  }
  model.n_data = jnd.get<long>();
  model.n_rejected = jnr.get<long>();
  ReadArray(Need(j, "mean_x", file, ""), file, "mean_x", model.mean_x.data(), n);
  ReadArray(Need(j, "var_x", file, ""), file, "var_x", model.var_x.data(), n);
  const json& outs = Need(j, "outputs", file, "");
  if (!outs.is_array() || static_cast<int>(outs.size()) != c.n_out) {
    throw ConfigError(file, "outputs",
                      "must be an array of n_out = " + std::to_string(c.n_out) + " entries");
  }
  for (int o = 0; o < c.n_out; ++o) {
    const std::string po = "outputs[" + std::to_string(o) + "]";
    const json& jo = outs[static_cast<std::size_t>(o)];
    LwprSubModel& sub = model.sub[static_cast<std::size_t>(o)];
    sub.n_pruned = Need(jo, "n_pruned", file, po).get<long>();
    sub.n_capped = Need(jo, "n_capped", file, po).get<long>();
    const json& fields = Need(jo, "fields", file, po);
    if (!fields.is_array() || static_cast<int>(fields.size()) > c.max_fields) {
      throw ConfigError(file, po + ".fields", "must be an array of at most max_fields entries");
    }
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const std::string pf = po + ".fields[" + std::to_string(k) + "]";
      const json& jf = fields[k];
      const json& jr = Need(jf, "n_reg", file, pf);
      if (!jr.is_number_integer() || jr.get<int>() < 1 || jr.get<int>() > c.effective_max_reg()) {
        throw ConfigError(file, pf + ".n_reg", "must be an integer in [1, max_reg]");
      }
      LwprField f;
      f.n_reg = jr.get<int>();
      const json& jt = Need(jf, "trustworthy", file, pf);
      if (!jt.is_boolean()) throw ConfigError(file, pf + ".trustworthy", "must be true or false");
      f.trustworthy = jt.get<bool>();
      double tmp[3];
      ReadArray(json::array({Need(jf, "beta0", file, pf), Need(jf, "sum_e2", file, pf),
                             Need(jf, "SSp", file, pf)}),
                file, pf + ".{beta0,sum_e2,SSp}", tmp, 3);
      f.beta0 = tmp[0];
      f.sum_e2 = tmp[1];
      f.SSp = tmp[2];
      const Layout l = MakeLayout(n, f.n_reg, c.diag_only);
      f.data.resize(l.total());
      for (int s = 0; s < kNumSections; ++s) {
        ReadArray(Need(jf, kSectionNames[s], file, pf), file, pf + "." + kSectionNames[s],
                  f.data.data() + l.offset[s], l.size(s));
      }
      std::vector<double> centre(static_cast<std::size_t>(n)), metric(static_cast<std::size_t>(mk));
      ReadArray(Need(jf, "centre", file, pf), file, pf + ".centre", centre.data(), n);
      ReadArray(Need(jf, "metric_scan", file, pf), file, pf + ".metric_scan", metric.data(), mk);
      AppendScanEntries(c, &sub, centre.data(), metric.data());
      sub.rfs.push_back(std::move(f));
    }
  }
  return model;
}

void SaveLwprModel(const LwprModel& model, const std::filesystem::path& path) {
  WriteFileAtomic(path, LwprModelToJson(model).dump() + "\n");
}

LwprModel LoadLwprModel(const std::filesystem::path& path) {
  return LwprModelFromJson(ReadJsonFile(path), path.string());
}

}  // namespace adb::learn
