// Row/column argmax of S = A B^T without materialising S. B is packed into
// panels of 16 columns ([d][16] each); column chunks of 256 keep the panels in
// L2 while all rows of a stripe stream past them. A 4 x 16 micro-tile of S is
// computed in registers, then folded into the running row maxima (per lane,
// strict > keeps the first index) and the column maxima of the stripe.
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

void rows_portable(const Problem& p, int i0, int chunk0, int chunk1, const StripeOut& o) {
  const float* rows[kRows];
  for (int r = 0; r < kRows; ++r) rows[r] = p.a + static_cast<std::size_t>(std::min(i0 + r, p.na - 1)) * static_cast<std::size_t>(p.d);
  const int valid_rows = std::min(kRows, p.na - i0);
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

__attribute__((target("avx2,fma"))) void rows_avx2(const Problem& p, int i0, int chunk0, int chunk1,
                                                   const StripeOut& o) {
  const float* rows[kRows];
  for (int r = 0; r < kRows; ++r) rows[r] = p.a + static_cast<std::size_t>(std::min(i0 + r, p.na - 1)) * static_cast<std::size_t>(p.d);
  const int valid_rows = std::min(kRows, p.na - i0);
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
    float best = kNegInf;
    std::int32_t arg = -1;
    for (int l = 0; l < kPanel; ++l) {
      if (j[l] >= 0) fold(v[l], j[l], best, arg);
    }
    if (arg >= 0 && best > o.row_best[i0 + r]) {
      o.row_best[i0 + r] = best;
      o.row_arg[i0 + r] = arg;
    }
  }
}

bool use_avx2(GemmKernel kernel) { return kernel == GemmKernel::kAuto && simd_kernel_available(); }

/// One stripe: rows [r0, r1) against all columns, chunk by chunk.
class StripeBody final : public cv::ParallelLoopBody {
 public:
  StripeBody(const Problem& p, const StripeOut* outs, const int* bounds, bool avx2)
      : p_(p), outs_(outs), bounds_(bounds), avx2_(avx2) {}
  void operator()(const cv::Range& range) const override {
    for (int s = range.start; s < range.end; ++s) run(s);
  }

 private:
  void run(int s) const {
    const StripeOut& o = outs_[s];
    for (int chunk0 = 0; chunk0 < p_.panels; chunk0 += kChunkPanels) {
      const int chunk1 = std::min(p_.panels, chunk0 + kChunkPanels);
      for (int i0 = bounds_[s]; i0 < bounds_[s + 1]; i0 += kRows) {
        if (avx2_) {
          rows_avx2(p_, i0, chunk0, chunk1, o);
        } else {
          rows_portable(p_, i0, chunk0, chunk1, o);
        }
      }
    }
  }

  const Problem& p_;
  const StripeOut* outs_;
  const int* bounds_;
  bool avx2_;
};

constexpr int kMaxStripes = 64;

void pack_panels(const float* b, int nb, int d, int panels, std::vector<float>& packed) {
  // 32-byte alignment of every panel row: the vector is over-allocated by 8 floats and offset.
  packed.resize(static_cast<std::size_t>(panels) * static_cast<std::size_t>(d) * kPanel + 8);
  float* base = packed.data();
  const auto misalign = reinterpret_cast<std::uintptr_t>(base) % 32;
  if (misalign != 0) base += (32 - misalign) / sizeof(float);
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

const float* aligned_panels(const std::vector<float>& packed) {
  const float* base = packed.data();
  const auto misalign = reinterpret_cast<std::uintptr_t>(base) % 32;
  return misalign == 0 ? base : base + (32 - misalign) / sizeof(float);
}

}  // namespace

bool simd_kernel_available() {
  static const bool available = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return available;
}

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
  const Problem problem{a, na, aligned_panels(packed_b_), panels, nb, d};
  const StripeBody body(problem, outs, bounds, use_avx2(kernel));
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
