#pragma once
// Keypoint <-> visual-map-point bookkeeping across frames (../shared/DESIGN.md
// §6 steps 2-4). Each frame keeps its features and, per keypoint, the map
// point it carries (kNoMapPoint when none). A match between a previous-frame
// keypoint that carries a map point and a current keypoint is a 2D-3D
// correspondence; the association is carried to the current keypoint only
// when the correspondence survives validation and local mapping.
#include <cstdint>
#include <vector>

#include <hylivo/common/types.hpp>
#include <hylivo/features/features.hpp>

namespace hylivo::hybrid {

using MapPointId = std::int64_t;
constexpr MapPointId kNoMapPoint = -1;

struct TrackedFrame {
  TimeNs stamp = 0;
  bool valid = false;                  ///< false before the first frame
  features::Features features;         ///< keypoints in camera-image pixels
  std::vector<MapPointId> map_point;   ///< per keypoint

  /// Starts a frame: no keypoint carries a map point yet.
  void reset_associations() { map_point.assign(features.keypoints.size(), kNoMapPoint); }
  [[nodiscard]] int tracked_count() const;
};

struct Correspondence {
  int keypoint = -1;                 ///< index in the current frame
  MapPointId map_point = kNoMapPoint;
  float confidence = 0.F;            ///< the matcher's confidence
  int previous = -1;                 ///< the matched keypoint's index in the previous frame
};

/// Matches are (index_a: previous keypoint, index_b: current keypoint). Keeps
/// those whose previous keypoint carries a map point, at most one per map
/// point and per current keypoint (the most confident wins), sorted by current keypoint.
/// Throws hylivo::Error(kInternal) for an index outside either frame.
void correspondences_from_matches(const std::vector<features::Match>& matches, const TrackedFrame& previous,
                                  int current_keypoints, std::vector<Correspondence>& out);

}  // namespace hylivo::hybrid
