// The AVX2 variant of LWPR's diagonal-D scan (see lwpr_scan.h). This file alone is compiled
// with -mavx2 and uses no inline function shared with other translation units, so that no
// AVX2 code can reach the rest of the program.

#include <immintrin.h>

#include <cstddef>

#include "learn/lwpr_scan.h"

namespace adb::learn::internal {
namespace {

template <int kN>
int ScanBlocks(const double* c, const double* met, const double* x, int n_run, int n_rf,
               double q_stop, int* index, double* q_out) {
  const int n = kN > 0 ? kN : n_run;
  const std::size_t block = static_cast<std::size_t>(kScanLanes) * static_cast<std::size_t>(n);
  const __m256d stop = _mm256_set1_pd(q_stop);
  int m = 0;
  for (int k0 = 0; k0 < n_rf; k0 += kScanLanes, c += block, met += block) {
    __m256d q = _mm256_setzero_pd();
    int j = 0;
    bool all_out = false;
    for (; j + 2 <= n; j += 2) {
      const __m256d d0 = _mm256_sub_pd(_mm256_broadcast_sd(x + j), _mm256_loadu_pd(c + 4 * j));
      const __m256d d1 =
          _mm256_sub_pd(_mm256_broadcast_sd(x + j + 1), _mm256_loadu_pd(c + 4 * j + 4));
      q = _mm256_add_pd(q, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(met + 4 * j), d0), d0));
      q = _mm256_add_pd(q, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(met + 4 * j + 4), d1), d1));
      if (_mm256_movemask_pd(_mm256_cmp_pd(q, stop, _CMP_LT_OQ)) == 0) {
        all_out = true;
        break;
      }
    }
    if (all_out) continue;
    if (j < n) {
      const __m256d d = _mm256_sub_pd(_mm256_broadcast_sd(x + j), _mm256_loadu_pd(c + 4 * j));
      q = _mm256_add_pd(q, _mm256_mul_pd(_mm256_mul_pd(_mm256_loadu_pd(met + 4 * j), d), d));
    }
    const int in = _mm256_movemask_pd(_mm256_cmp_pd(q, stop, _CMP_LT_OQ));
    if (in == 0) continue;
    alignas(32) double qs[kScanLanes];
    _mm256_store_pd(qs, q);
    const int lanes = n_rf - k0 < kScanLanes ? n_rf - k0 : kScanLanes;
    for (int b = 0; b < lanes; ++b) {
      if ((in >> b) & 1) {
        index[m] = k0 + b;
        q_out[m] = qs[b];
        ++m;
      }
    }
  }
  return m;
}

}  // namespace

int ScanDiagAvx2(const double* c, const double* metric, const double* x, int n, int n_rf,
                 double q_stop, int* index, double* q) {
  switch (n) {
    case 9:
      return ScanBlocks<9>(c, metric, x, n, n_rf, q_stop, index, q);
    case 21:
      return ScanBlocks<21>(c, metric, x, n, n_rf, q_stop, index, q);
    default:
      return ScanBlocks<0>(c, metric, x, n, n_rf, q_stop, index, q);
  }
}

}  // namespace adb::learn::internal
