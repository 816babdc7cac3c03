#pragma once
// Mutual-argmax match selection on a log-score matrix, as `filter_matches`
// of cvg/LightGlue and the final step of MagicLeap's SuperGlue (identical
// definitions): i and j match when each is the other's argmax, the score is
// exp(score[i, j]) and must exceed the threshold.
#include <vector>

#include <hylivo/glue/nn.hpp>

namespace hylivo::glue {

class MutualFilter {
 public:
  /// `scores`: the M x N block (no dustbins). Outputs are resized to M and N.
  void run(const CRef& scores, float threshold);

  std::vector<int> matches0, matches1;  ///< partner or -1
  std::vector<float> scores0, scores1;  ///< exp(max) if mutual else 0

 private:
  std::vector<int> argmax0_, argmax1_;
  std::vector<float> max0_, max1_;
};

}  // namespace hylivo::glue
