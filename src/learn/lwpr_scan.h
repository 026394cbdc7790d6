#pragma once

/// @file
/// The diagonal-D activation scan of LWPR over lane-blocked centres and metrics (internal to
/// lwpr.cc and its AVX2 translation unit). Fields come in blocks of kScanLanes: entry j of
/// field k sits at (k / kScanLanes) kScanLanes n + j kScanLanes + k % kScanLanes, so that the
/// squared distances q = Σ_j D_jj (x_j − c_j)² of a block are computed side by side, each lane
/// with exactly the operations, in the order, of the scalar sum over j = 0, 1, ...

namespace adb::learn::internal {

/// Fields per block of the scan's arrays.
inline constexpr int kScanLanes = 4;

/// Writes the fields whose q is below q_stop (index to `index`, q to `q`, ascending index order)
/// and returns their number. Partial sums are compared with q_stop after every second term; a
/// block stops when all its lanes have reached q_stop (the terms are nonnegative, so such a sum
/// only grows). `c` and `metric`: the blocked centres and D diagonals of n_rf fields over n
/// inputs; `x`: the input (n). Uses AVX2 (without FMA); call only where the CPU has it.
int ScanDiagAvx2(const double* c, const double* metric, const double* x, int n, int n_rf,
                 double q_stop, int* index, double* q);

/// True when ScanDiagAvx2 is compiled in and the CPU supports AVX2 (defined in lwpr.cc, which is
/// compiled for the baseline instruction set).
bool HaveScanDiagAvx2();

}  // namespace adb::learn::internal
