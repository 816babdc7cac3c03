#pragma once
// Tuning of the hybrid visual module (YAML section `hybrid:`), the paper's values.
namespace hylivo::hybrid {

struct HybridConfig {
  double ransac_reprojection_px = 4.0;  ///< max reprojection error of an inlier (px)
  int lidar_window_px = 3;              ///< window for the keypoint-LiDAR association
};

template <class V>
void fields(V& v, HybridConfig& c) {
  v("ransac_reprojection_px", c.ransac_reprojection_px, "inlier reprojection threshold (px)");
  v("lidar_window_px", c.lidar_window_px, "window for the keypoint-LiDAR point association (px)");
}

}  // namespace hylivo::hybrid
