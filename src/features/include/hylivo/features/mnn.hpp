#pragma once
// Mutual nearest neighbour matching of unit float descriptors (XFeat.match):
// S = A B^T (cosine similarity), j*(i) = argmax_j S, i*(j) = argmax_i S (first
// index on ties), keep i when i*(j*(i)) == i and, if min_cossim > 0, S > min_cossim.
#include <cstdint>
#include <string>
#include <vector>

#include <hylivo/features/config.hpp>
#include <hylivo/features/features.hpp>

namespace hylivo::features {

/// Row and column maxima of S = A B^T, computed tile by tile without storing S.
struct SimilarityArgmax {
  std::vector<float> row_best;
  std::vector<std::int32_t> row_arg;
  std::vector<float> col_best;
  std::vector<std::int32_t> col_arg;
};

/// kAuto: AVX-512 where the CPU has it, else AVX2+FMA, else portable; kAvx2:
/// at most AVX2 (the SIMD kernels give the same floats); kPortable: no SIMD.
enum class GemmKernel { kAuto, kAvx2, kPortable };

/// Reusable buffers (packed B, per-stripe column maxima): no allocation once
/// they have grown to the largest problem seen.
class SimilarityWorkspace {
 public:
  /// `a`: na x d row-major, `b`: nb x d row-major. `stripes` > 1 splits the rows
  /// over OpenCV's thread pool (results do not depend on it).
  void compute(const float* a, int na, const float* b, int nb, int d, int stripes, GemmKernel kernel,
               SimilarityArgmax& out);

 private:
  std::vector<float> packed_b_;
  std::vector<float> stripe_col_best_;
  std::vector<std::int32_t> stripe_col_arg_;
};

/// True when the AVX2+FMA kernel is used on this CPU.
bool simd_kernel_available();

class MnnMatcher final : public Matcher {
 public:
  explicit MnnMatcher(const MnnConfig& config, int threads = 0, GemmKernel kernel = GemmKernel::kAuto);
  void match(const Features& a, const Features& b, std::vector<Match>& out) override;
  /// Row maxima of the given rows against all of b, then the column maxima of
  /// the columns they chose against all of a: the mutual check needs no other
  /// similarity (≈ 2·|rows|/|a| of the full product).
  void match_rows(const Features& a, std::span<const int> rows_a, const Features& b,
                  std::vector<Match>& out) override;
  [[nodiscard]] std::string name() const override { return "mnn"; }

 private:
  MnnConfig config_;
  int stripes_ = 1;
  GemmKernel kernel_;
  SimilarityWorkspace workspace_;
  SimilarityArgmax argmax_;
  // match_rows(): gathered rows of a and columns of b, and the second product.
  std::vector<float> rows_;
  std::vector<float> cols_;
  std::vector<std::int32_t> col_index_;
  SimilarityArgmax col_argmax_;
};

}  // namespace hylivo::features
