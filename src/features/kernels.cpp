#include <hylivo/features/kernels.hpp>

#include <atomic>
#include <cstdlib>
#include <cstring>

#include <Eigen/Core>
#include <unsupported/Eigen/SpecialFunctions>

namespace hylivo::kernels {

namespace {

using MatrixRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;

namespace baseline {

void gemm(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
          const float* bias) {
  const Eigen::Map<const MatrixRM, 0, Stride> A(a, m, k, Stride(lda));
  const Eigen::Map<const MatrixRM, 0, Stride> B(b, k, n, Stride(ldb));
  Eigen::Map<MatrixRM, 0, Stride> C(c, m, n, Stride(ldc));
  C.noalias() = A * B;
  if (bias != nullptr) C.rowwise() += Eigen::Map<const Eigen::RowVectorXf>(bias, n);
}

void exp_rows(float* x, Index rows, Index cols, Index ld, float scale, float* sums) {
  Eigen::Map<MatrixRM, 0, Stride> X(x, rows, cols, Stride(ld));
  for (Index r = 0; r < rows; ++r) {
    auto row = X.row(r).array();
    row = ((row - row.maxCoeff()) * scale).exp();
    sums[r] = row.sum();
  }
}

void gelu_rows(float* x, Index rows, Index cols, Index ld) {
  Eigen::Map<MatrixRM, 0, Stride> X(x, rows, cols, Stride(ld));
  const float inv_sqrt2 = 0.70710678118654752F;
  auto a = X.array();
  a = 0.5F * a * (1.F + (a * inv_sqrt2).erf());
}

void row_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum) {
  const Eigen::Map<const MatrixRM, 0, Stride> X(x, rows, cols, Stride(ld));
  for (Index r = 0; r < rows; ++r) {
    max[r] = X.row(r).maxCoeff();
    sum[r] = (X.row(r).array() - max[r]).exp().sum();
  }
}

void col_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum) {
  const Eigen::Map<const MatrixRM, 0, Stride> X(x, rows, cols, Stride(ld));
  Eigen::Map<Eigen::RowVectorXf> mx(max, cols), sm(sum, cols);
  mx = X.row(0);
  for (Index r = 1; r < rows; ++r) mx = mx.cwiseMax(X.row(r));
  sm.setZero();
  for (Index r = 0; r < rows; ++r) sm.array() += (X.row(r).array() - mx.array()).exp();
}

}  // namespace baseline

#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace avx2 {
using V = float __attribute__((vector_size(32), aligned(4)));
using VI = int __attribute__((vector_size(32), aligned(4)));
constexpr int kLanes = 8;
constexpr int kRows = 6;  // 12 accumulators of 16 ymm registers
#include "kernels_simd.inc"
}  // namespace avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f,fma")
namespace avx512 {
using V = float __attribute__((vector_size(64), aligned(4)));
using VI = int __attribute__((vector_size(64), aligned(4)));
constexpr int kLanes = 16;
constexpr int kRows = 8;  // 16 accumulators of 32 zmm registers
#include "kernels_simd.inc"
}  // namespace avx512
#pragma GCC pop_options

struct Table {
  decltype(&baseline::gemm) gemm;
  decltype(&baseline::exp_rows) exp_rows;
  decltype(&baseline::gelu_rows) gelu_rows;
  decltype(&baseline::row_max_sumexp) row_max_sumexp;
  decltype(&baseline::col_max_sumexp) col_max_sumexp;
  const char* name;
};

#define HYLIVO_KERNEL_TABLE(ns) \
  Table { &ns::gemm, &ns::exp_rows, &ns::gelu_rows, &ns::row_max_sumexp, &ns::col_max_sumexp, #ns }
constexpr Table kBaseline = HYLIVO_KERNEL_TABLE(baseline);
constexpr Table kAvx2 = HYLIVO_KERNEL_TABLE(avx2);
constexpr Table kAvx512 = HYLIVO_KERNEL_TABLE(avx512);
#undef HYLIVO_KERNEL_TABLE

bool supported(const Table& t) {
  __builtin_cpu_init();
  if (&t == &kAvx512) return __builtin_cpu_supports("avx512f") != 0;
  if (&t == &kAvx2) return __builtin_cpu_supports("avx2") != 0 && __builtin_cpu_supports("fma") != 0;
  return true;
}

// The widest supported; HYLIVO_GLUE_KERNELS=baseline|avx2|avx512 narrows it
// (to compare them; a wider one than the CPU has is ignored).
const Table& choose() {
  const char* forced = std::getenv("HYLIVO_GLUE_KERNELS");
  for (const Table* t : {&kAvx512, &kAvx2}) {
    if (forced != nullptr && std::strcmp(forced, t->name) != 0) continue;
    if (supported(*t)) return *t;
  }
  return kBaseline;
}

std::atomic<const Table*>& current() {
  static std::atomic<const Table*> t{&choose()};
  return t;
}

const Table& table() { return *current().load(std::memory_order_relaxed); }

}  // namespace

bool select_isa(const char* name) {
  for (const Table* t : {&kAvx512, &kAvx2, &kBaseline}) {
    if (std::strcmp(name, t->name) == 0 && supported(*t)) {
      current().store(t);
      return true;
    }
  }
  return false;
}

void gemm(Index m, Index n, Index k, const float* a, Index lda, const float* b, Index ldb, float* c, Index ldc,
          const float* bias) {
  if (m <= 0 || n <= 0) return;
  table().gemm(m, n, k, a, lda, b, ldb, c, ldc, bias);
}

void exp_rows(float* x, Index rows, Index cols, Index ld, float scale, float* sums) {
  if (rows <= 0 || cols <= 0) return;
  table().exp_rows(x, rows, cols, ld, scale, sums);
}

void gelu_rows(float* x, Index rows, Index cols, Index ld) {
  if (rows > 0 && cols > 0) table().gelu_rows(x, rows, cols, ld);
}

void row_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum) {
  if (rows > 0 && cols > 0) table().row_max_sumexp(x, rows, cols, ld, max, sum);
}

void col_max_sumexp(const float* x, Index rows, Index cols, Index ld, float* max, float* sum) {
  if (rows > 0 && cols > 0) table().col_max_sumexp(x, rows, cols, ld, max, sum);
}

const char* isa() { return table().name; }

}  // namespace hylivo::kernels
