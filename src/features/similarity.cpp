// Row/column argmax of S = A B^T without materialising S. B is packed into
// panels of 16 columns ([d][16] each); column chunks of 256 keep the panels in
// L2 while all rows of a stripe stream past them. A micro-tile of S (AVX-512:
// 8 rows x 32 columns, AVX2: 4 x 16) is computed in registers, then folded
// into the running row maxima (per lane, strict > keeps the first index) and
// the column maxima of the stripe. Every similarity is the same chain of FMAs
// over k in both SIMD kernels, so they give the same floats.
#include <immintrin.h>

#include <algorithm>
#include <cstring>
#include <limits>

#include <opencv2/core/utility.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/mnn.hpp>

namespace hylivo::features {

namespace {

constexpr int kPanel = 16;
constexpr int kRows = 4;
constexpr int kChunkPanels = 16;
constexpr float kNegInf = -std::numeric_limits<float>::infinity();

struct Problem {
  const float* a;
  int na;
  const float* packed;  ///< panels of B
  int panels;
  int nb;
  int d;
};

struct StripeOut {
  float* row_best;
  std::int32_t* row_arg;
  float* col_best;  ///< nb padded to panels * 16
  std::int32_t* col_arg;
};

/// Merges a candidate (value, index) into a running best (larger wins, ties: smaller index).
inline void fold(float v, std::int32_t j, float& best, std::int32_t& arg) {
  if (v > best || (v == best && j < arg)) {
    best = v;
    arg = j;
  }
}

/// The per-lane row maxima of one row (16 lanes, index -1: none) folded into the stripe's row maximum.
inline void merge_row_lanes(const float* v, const std::int32_t* j, int i, const StripeOut& o) {
  float best = kNegInf;
  std::int32_t arg = -1;
  for (int l = 0; l < kPanel; ++l) {
    if (j[l] >= 0) fold(v[l], j[l], best, arg);
  }
  if (arg >= 0 && best > o.row_best[i]) {
    o.row_best[i] = best;
    o.row_arg[i] = arg;
  }
}

void rows_portable(const Problem& p, int i0, int i_end, int chunk0, int chunk1, const StripeOut& o) {
  const float* rows[kRows];
  for (int r = 0; r < kRows; ++r) rows[r] = p.a + static_cast<std::size_t>(std::min(i0 + r, p.na - 1)) * static_cast<std::size_t>(p.d);
  const int valid_rows = std::min(kRows, i_end - i0);
  for (int panel = chunk0; panel < chunk1; ++panel) {
    float acc[kRows][kPanel] = {};
    const float* pb = p.packed + static_cast<std::size_t>(panel) * static_cast<std::size_t>(p.d) * kPanel;
    for (int k = 0; k < p.d; ++k) {
      for (int r = 0; r < kRows; ++r) {
        const float av = rows[r][k];
        for (int jj = 0; jj < kPanel; ++jj) acc[r][jj] += av * pb[k * kPanel + jj];
      }
    }
    const int j0 = panel * kPanel;
    const int valid_cols = std::min(kPanel, p.nb - j0);
    for (int r = 0; r < valid_rows; ++r) {
      for (int jj = 0; jj < valid_cols; ++jj) {
        const float v = acc[r][jj];
        const int i = i0 + r;
        if (v > o.row_best[i]) {
          o.row_best[i] = v;
          o.row_arg[i] = j0 + jj;
        }
        if (v > o.col_best[j0 + jj]) {
          o.col_best[j0 + jj] = v;
          o.col_arg[j0 + jj] = i;
        }
      }
    }
  }
}

__attribute__((target("avx2,fma"))) void rows_avx2(const Problem& p, int i0, int i_end, int chunk0, int chunk1,
                                                   const StripeOut& o) {
  const float* rows[kRows];
  for (int r = 0; r < kRows; ++r) rows[r] = p.a + static_cast<std::size_t>(std::min(i0 + r, p.na - 1)) * static_cast<std::size_t>(p.d);
  const int valid_rows = std::min(kRows, i_end - i0);
  const __m256 neg_inf = _mm256_set1_ps(kNegInf);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  __m256 row_v[kRows][2];
  __m256i row_i[kRows][2];
  for (int r = 0; r < kRows; ++r) {
    for (int h = 0; h < 2; ++h) {
      row_v[r][h] = neg_inf;
      row_i[r][h] = _mm256_set1_epi32(-1);
    }
  }
  for (int panel = chunk0; panel < chunk1; ++panel) {
    __m256 acc[kRows][2];
    for (auto& row : acc) row[0] = row[1] = _mm256_setzero_ps();
    const float* pb = p.packed + static_cast<std::size_t>(panel) * static_cast<std::size_t>(p.d) * kPanel;
    for (int k = 0; k < p.d; ++k) {
      const __m256 b0 = _mm256_load_ps(pb + k * kPanel);
      const __m256 b1 = _mm256_load_ps(pb + k * kPanel + 8);
      for (int r = 0; r < kRows; ++r) {
        const __m256 av = _mm256_broadcast_ss(rows[r] + k);
        acc[r][0] = _mm256_fmadd_ps(av, b0, acc[r][0]);
        acc[r][1] = _mm256_fmadd_ps(av, b1, acc[r][1]);
      }
    }
    const int j0 = panel * kPanel;
    for (int h = 0; h < 2; ++h) {
      const __m256i cols = _mm256_add_epi32(lane, _mm256_set1_epi32(j0 + 8 * h));
      const __m256 col_ok = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(p.nb), cols));
      __m256 best = neg_inf;
      __m256i best_i = _mm256_set1_epi32(-1);
      for (int r = 0; r < kRows; ++r) {
        const __m256 v = (r < valid_rows) ? _mm256_blendv_ps(neg_inf, acc[r][h], col_ok) : neg_inf;
        const __m256 up_row = _mm256_cmp_ps(v, row_v[r][h], _CMP_GT_OQ);
        row_v[r][h] = _mm256_blendv_ps(row_v[r][h], v, up_row);
        row_i[r][h] = _mm256_castps_si256(
            _mm256_blendv_ps(_mm256_castsi256_ps(row_i[r][h]), _mm256_castsi256_ps(cols), up_row));
        const __m256 up_col = _mm256_cmp_ps(v, best, _CMP_GT_OQ);
        best = _mm256_blendv_ps(best, v, up_col);
        best_i = _mm256_castps_si256(_mm256_blendv_ps(_mm256_castsi256_ps(best_i),
                                                      _mm256_castsi256_ps(_mm256_set1_epi32(i0 + r)), up_col));
      }
      float* cb = o.col_best + j0 + 8 * h;
      std::int32_t* ca = o.col_arg + j0 + 8 * h;
      const __m256 stored = _mm256_loadu_ps(cb);
      const __m256 up = _mm256_cmp_ps(best, stored, _CMP_GT_OQ);
      _mm256_storeu_ps(cb, _mm256_blendv_ps(stored, best, up));
      const __m256 stored_i = _mm256_loadu_ps(reinterpret_cast<const float*>(ca));
      _mm256_storeu_ps(reinterpret_cast<float*>(ca), _mm256_blendv_ps(stored_i, _mm256_castsi256_ps(best_i), up));
    }
  }
  for (int r = 0; r < valid_rows; ++r) {
    alignas(32) float v[kPanel];
    alignas(32) std::int32_t j[kPanel];
    _mm256_store_ps(v, row_v[r][0]);
    _mm256_store_ps(v + 8, row_v[r][1]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(j), row_i[r][0]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(j + 8), row_i[r][1]);
    merge_row_lanes(v, j, i0 + r, o);
  }
}

constexpr int kRows512 = 8;

/// One panel of an AVX-512 tile folded into the row and column maxima.
__attribute__((target("avx512f"))) inline void fold_panel_avx512(const __m512 (&acc)[kRows512], int panel, int i0,
                                                                 int valid_rows, int nb, __m512 (&row_v)[kRows512],
                                                                 __m512i (&row_i)[kRows512], const StripeOut& o) {
  const int j0 = panel * kPanel;
  const __m512i cols = _mm512_add_epi32(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15),
                                        _mm512_set1_epi32(j0));
  const __mmask16 col_ok = _mm512_cmplt_epi32_mask(cols, _mm512_set1_epi32(nb));
  const __m512 neg_inf = _mm512_set1_ps(kNegInf);
  __m512 best = neg_inf;
  __m512i best_i = _mm512_set1_epi32(-1);
  for (int r = 0; r < kRows512; ++r) {
    if (r >= valid_rows) break;
    const __m512 v = _mm512_mask_mov_ps(neg_inf, col_ok, acc[r]);
    const __mmask16 up_row = _mm512_cmp_ps_mask(v, row_v[r], _CMP_GT_OQ);
    row_v[r] = _mm512_mask_mov_ps(row_v[r], up_row, v);
    row_i[r] = _mm512_mask_mov_epi32(row_i[r], up_row, cols);
    const __mmask16 up_col = _mm512_cmp_ps_mask(v, best, _CMP_GT_OQ);
    best = _mm512_mask_mov_ps(best, up_col, v);
    best_i = _mm512_mask_mov_epi32(best_i, up_col, _mm512_set1_epi32(i0 + r));
  }
  float* cb = o.col_best + j0;
  std::int32_t* ca = o.col_arg + j0;
  const __mmask16 up = _mm512_cmp_ps_mask(best, _mm512_loadu_ps(cb), _CMP_GT_OQ);
  _mm512_mask_storeu_ps(cb, up, best);
  _mm512_mask_storeu_epi32(ca, up, best_i);
}

/// Rows [i0, min(i0 + 8, i_end)) against the panels [chunk0, chunk1), two panels at a time.
__attribute__((target("avx512f"))) void rows_avx512(const Problem& p, int i0, int i_end, int chunk0, int chunk1,
                                                    const StripeOut& o) {
  const float* rows[kRows512];
  for (int r = 0; r < kRows512; ++r) {
    rows[r] = p.a + static_cast<std::size_t>(std::min(i0 + r, p.na - 1)) * static_cast<std::size_t>(p.d);
  }
  const int valid_rows = std::min(kRows512, i_end - i0);
  __m512 row_v[kRows512];
  __m512i row_i[kRows512];
  for (int r = 0; r < kRows512; ++r) {
    row_v[r] = _mm512_set1_ps(kNegInf);
    row_i[r] = _mm512_set1_epi32(-1);
  }
  const std::size_t panel_floats = static_cast<std::size_t>(p.d) * kPanel;
  int panel = chunk0;
  for (; panel + 1 < chunk1; panel += 2) {
    __m512 acc0[kRows512];
    __m512 acc1[kRows512];
    for (int r = 0; r < kRows512; ++r) acc0[r] = acc1[r] = _mm512_setzero_ps();
    const float* pb0 = p.packed + static_cast<std::size_t>(panel) * panel_floats;
    const float* pb1 = pb0 + panel_floats;
    for (int k = 0; k < p.d; ++k) {
      const __m512 b0 = _mm512_load_ps(pb0 + k * kPanel);
      const __m512 b1 = _mm512_load_ps(pb1 + k * kPanel);
      for (int r = 0; r < kRows512; ++r) {
        const __m512 av = _mm512_set1_ps(rows[r][k]);
        acc0[r] = _mm512_fmadd_ps(av, b0, acc0[r]);
        acc1[r] = _mm512_fmadd_ps(av, b1, acc1[r]);
      }
    }
    fold_panel_avx512(acc0, panel, i0, valid_rows, p.nb, row_v, row_i, o);
    fold_panel_avx512(acc1, panel + 1, i0, valid_rows, p.nb, row_v, row_i, o);
  }
  if (panel < chunk1) {
    __m512 acc[kRows512];
    for (auto& a : acc) a = _mm512_setzero_ps();
    const float* pb = p.packed + static_cast<std::size_t>(panel) * panel_floats;
    for (int k = 0; k < p.d; ++k) {
      const __m512 b = _mm512_load_ps(pb + k * kPanel);
      for (int r = 0; r < kRows512; ++r) acc[r] = _mm512_fmadd_ps(_mm512_set1_ps(rows[r][k]), b, acc[r]);
    }
    fold_panel_avx512(acc, panel, i0, valid_rows, p.nb, row_v, row_i, o);
  }
  for (int r = 0; r < valid_rows; ++r) {
    alignas(64) float v[kPanel];
    alignas(64) std::int32_t j[kPanel];
    _mm512_store_ps(v, row_v[r]);
    _mm512_store_si512(j, row_i[r]);
    merge_row_lanes(v, j, i0 + r, o);
  }
}

enum class Kernel { kPortable, kAvx2, kAvx512 };

bool has_avx2() {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}

bool has_avx512() {
  static const bool available = __builtin_cpu_supports("avx512f");
  return available;
}

Kernel pick(GemmKernel kernel) {
  if (kernel == GemmKernel::kPortable || !has_avx2()) return Kernel::kPortable;
  if (kernel == GemmKernel::kAvx2 || !has_avx512()) return Kernel::kAvx2;
  return Kernel::kAvx512;
}

/// One stripe: rows [r0, r1) against all columns, chunk by chunk.
class StripeBody final : public cv::ParallelLoopBody {
 public:
  StripeBody(const Problem& p, const StripeOut* outs, const int* bounds, Kernel kernel)
      : p_(p), outs_(outs), bounds_(bounds), kernel_(kernel) {}
  void operator()(const cv::Range& range) const override {
    for (int s = range.start; s < range.end; ++s) run(s);
  }

 private:
  void run(int s) const {
    const StripeOut& o = outs_[s];
    for (int chunk0 = 0; chunk0 < p_.panels; chunk0 += kChunkPanels) {
      const int chunk1 = std::min(p_.panels, chunk0 + kChunkPanels);
      const int i_end = bounds_[s + 1];
      switch (kernel_) {
        case Kernel::kAvx512:
          for (int i0 = bounds_[s]; i0 < i_end; i0 += kRows512) rows_avx512(p_, i0, i_end, chunk0, chunk1, o);
          break;
        case Kernel::kAvx2:
          for (int i0 = bounds_[s]; i0 < i_end; i0 += kRows) rows_avx2(p_, i0, i_end, chunk0, chunk1, o);
          break;
        case Kernel::kPortable:
          for (int i0 = bounds_[s]; i0 < i_end; i0 += kRows) rows_portable(p_, i0, i_end, chunk0, chunk1, o);
          break;
      }
    }
  }

  const Problem& p_;
  const StripeOut* outs_;
  const int* bounds_;
  Kernel kernel_;
};

constexpr int kMaxStripes = 64;

/// The first 64-byte aligned float of a buffer.
template <class T>
T* aligned_panels(T* base) {
  const auto misalign = reinterpret_cast<std::uintptr_t>(base) % 64;
  return misalign == 0 ? base : base + (64 - misalign) / sizeof(float);
}

void pack_panels(const float* b, int nb, int d, int panels, std::vector<float>& packed) {
  // 64-byte alignment of every panel row: the vector is over-allocated by 16 floats and offset.
  packed.resize(static_cast<std::size_t>(panels) * static_cast<std::size_t>(d) * kPanel + 16);
  float* base = aligned_panels(packed.data());
  for (int panel = 0; panel < panels; ++panel) {
    float* dst = base + static_cast<std::size_t>(panel) * static_cast<std::size_t>(d) * kPanel;
    for (int jj = 0; jj < kPanel; ++jj) {
      const int j = panel * kPanel + jj;
      if (j < nb) {
        const float* src = b + static_cast<std::size_t>(j) * static_cast<std::size_t>(d);
        for (int k = 0; k < d; ++k) dst[k * kPanel + jj] = src[k];
      } else {
        for (int k = 0; k < d; ++k) dst[k * kPanel + jj] = 0.F;
      }
    }
  }
}

}  // namespace

bool simd_kernel_available() { return has_avx2(); }

void SimilarityWorkspace::compute(const float* a, int na, const float* b, int nb, int d, int stripes,
                                  GemmKernel kernel, SimilarityArgmax& out) {
  out.row_best.assign(static_cast<std::size_t>(na), kNegInf);
  out.row_arg.assign(static_cast<std::size_t>(na), -1);
  out.col_best.assign(static_cast<std::size_t>(nb), kNegInf);
  out.col_arg.assign(static_cast<std::size_t>(nb), -1);
  if (na == 0 || nb == 0) return;
  const int panels = (nb + kPanel - 1) / kPanel;
  const int padded = panels * kPanel;
  pack_panels(b, nb, d, panels, packed_b_);
  const int blocks = (na + kRows - 1) / kRows;
  stripes = std::clamp(stripes, 1, std::min(kMaxStripes, blocks));
  stripe_col_best_.assign(static_cast<std::size_t>(stripes) * static_cast<std::size_t>(padded), kNegInf);
  stripe_col_arg_.assign(static_cast<std::size_t>(stripes) * static_cast<std::size_t>(padded), -1);
  int bounds[kMaxStripes + 1];
  StripeOut outs[kMaxStripes];
  for (int s = 0; s <= stripes; ++s) bounds[s] = std::min(na, (blocks * s / stripes) * kRows);
  for (int s = 0; s < stripes; ++s) {
    const std::size_t offset = static_cast<std::size_t>(s) * static_cast<std::size_t>(padded);
    outs[s] = StripeOut{out.row_best.data(), out.row_arg.data(), stripe_col_best_.data() + offset,
                        stripe_col_arg_.data() + offset};
  }
  const Problem problem{a, na, aligned_panels(packed_b_.data()), panels, nb, d};
  const StripeBody body(problem, outs, bounds, pick(kernel));
  if (stripes == 1) {
    body(cv::Range(0, 1));
  } else {
    cv::parallel_for_(cv::Range(0, stripes), body, stripes);
  }
  // Stripes hold increasing rows: a later stripe wins a column only with a strictly larger value.
  for (int s = 0; s < stripes; ++s) {
    for (int j = 0; j < nb; ++j) {
      const float v = outs[s].col_best[j];
      if (v > out.col_best[static_cast<std::size_t>(j)]) {
        out.col_best[static_cast<std::size_t>(j)] = v;
        out.col_arg[static_cast<std::size_t>(j)] = outs[s].col_arg[j];
      }
    }
  }
}

}  // namespace hylivo::features
