#pragma once
// Single-thread dense kernels of the matchers (src/glue) and the XFeat backbone
// (xfeat_net.cpp), compiled for
// AVX-512, AVX2+FMA and a portable baseline; the widest one the CPU supports
// is chosen once at run time (the build itself targets the baseline ISA).
// Row-major matrices with leading dimensions (elements between rows).
#include <cstddef>

namespace hylivo::kernels {

using Index = std::ptrdiff_t;

/// c[m, n] = a[m, k] * b[k, n] (+ bias[n] per row when bias != nullptr).
void gemm(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
          const float* bias);

/// Per row r of x[rows, cols]: x <- exp(scale * (x - max_r)); sums[r] = row sum.
/// (softmax(scale * x) = x / sums after this; the division is left to the caller.)
void exp_rows(float* x, Index rows, Index cols, Index ld, float scale, float* sums);

/// Exact GELU in place: x / 2 (1 + erf(x / sqrt 2)).
void gelu_rows(float* x, Index rows, Index cols, Index ld);

/// Per row r of x[rows, cols]: max[r] and sum[r] = sum_j exp(x - max[r]).
void row_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum);
/// Per column j of x[rows, cols]: max[j] and sum[j] = sum_r exp(x - max[j]).
void col_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum);

/// Name of the kernels in use: "avx512", "avx2" or "baseline" (the widest the
/// CPU has, unless HYLIVO_GLUE_KERNELS names a narrower one).
const char* isa();
/// Uses the named kernels from now on (tests and benchmarks); false when the CPU lacks them.
bool select_isa(const char* name);

}  // namespace hylivo::kernels
