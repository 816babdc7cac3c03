#pragma once
// Output of the transformer matchers, over the original keypoints of both images
// (the reference implementations' matches0/matches1/matching_scores0/1).
#include <vector>

namespace hylivo::glue {

struct MatchResult {
  std::vector<int> matches0;  ///< partner in image 1, or -1
  std::vector<int> matches1;  ///< partner in image 0, or -1
  std::vector<float> scores0;  ///< matching score of every point of image 0 (0 if not mutual)
  std::vector<float> scores1;
  int layers_run = 0;          ///< LightGlue: layers executed (reference `stop`)
  std::vector<int> prune0;     ///< LightGlue: pruning counters (reference `prune0/1`)
  std::vector<int> prune1;
  std::vector<int> kept0;      ///< LightGlue: original indices of the points present at the end
  std::vector<int> kept1;
};

}  // namespace hylivo::glue
