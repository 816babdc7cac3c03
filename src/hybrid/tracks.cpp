#include <hylivo/hybrid/tracks.hpp>

#include <algorithm>

#include <hylivo/common/error.hpp>

namespace hylivo::hybrid {

int TrackedFrame::tracked_count() const {
  return static_cast<int>(std::count_if(map_point.begin(), map_point.end(),
                                        [](MapPointId id) { return id != kNoMapPoint; }));
}

void correspondences_from_matches(const std::vector<features::Match>& matches, const TrackedFrame& previous,
                                  int current_keypoints, std::vector<Correspondence>& out) {
  out.clear();
  const int previous_keypoints = static_cast<int>(previous.map_point.size());
  for (const auto& m : matches) {
    if (m.index_a < 0 || m.index_a >= previous_keypoints || m.index_b < 0 || m.index_b >= current_keypoints) {
      fail(ErrorCode::kInternal, "hybrid: match ({}, {}) outside the frames ({} and {} keypoints)", m.index_a,
           m.index_b, previous_keypoints, current_keypoints);
    }
    const MapPointId id = previous.map_point[static_cast<std::size_t>(m.index_a)];
    if (id != kNoMapPoint) out.push_back({m.index_b, id, m.confidence, m.index_a});
  }
  // Unique per map point, then per current keypoint: the most confident
  // wins (ties: the lower keypoint / map point index). Ends sorted by keypoint.
  const auto by_point = [](const Correspondence& a, const Correspondence& b) {
    if (a.map_point != b.map_point) return a.map_point < b.map_point;
    return a.confidence != b.confidence ? a.confidence > b.confidence : a.keypoint < b.keypoint;
  };
  std::sort(out.begin(), out.end(), by_point);
  out.erase(std::unique(out.begin(), out.end(),
                        [](const Correspondence& a, const Correspondence& b) { return a.map_point == b.map_point; }),
            out.end());
  const auto by_keypoint = [](const Correspondence& a, const Correspondence& b) {
    if (a.keypoint != b.keypoint) return a.keypoint < b.keypoint;
    return a.confidence != b.confidence ? a.confidence > b.confidence : a.map_point < b.map_point;
  };
  std::sort(out.begin(), out.end(), by_keypoint);
  out.erase(std::unique(out.begin(), out.end(),
                        [](const Correspondence& a, const Correspondence& b) { return a.keypoint == b.keypoint; }),
            out.end());
}

}  // namespace hylivo::hybrid
