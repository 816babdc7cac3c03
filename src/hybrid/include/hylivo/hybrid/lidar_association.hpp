#pragma once
// Descriptor-based local mapping, the LiDAR side (../shared/DESIGN.md §6 step 4,
// the paper's "3x3 window"): the LiDAR points of the current scan are
// projected into the image once per frame into a per-pixel index image (the
// nearest point along the ray wins a pixel, so occluded returns do not
// shadow visible ones); a keypoint then takes, among the points projected in
// the window centred on its pixel, the one closest to it in the image.
// No point in the window: the keypoint gets none and is discarded.
#include <vector>

#include <Eigen/Core>

namespace hylivo::hybrid {

class LidarAssociation {
 public:
  static constexpr int kNone = -1;

  /// `pixels[i]`, `depth[i]`: projection of LiDAR point i (pixel centres at
  /// integer coordinates) and its depth along the optical axis; points with
  /// depth <= 0 or outside the width x height image are ignored. Reuses its
  /// buffers (no allocation once sized). Throws hylivo::Error(kBadData) for
  /// mismatched inputs or a non-positive image size.
  void build(int width, int height, const std::vector<Eigen::Vector2d>& pixels,
             const std::vector<double>& depth);

  /// Index of the point closest to (u, v) among those in the window x window
  /// pixels around round(u, v); kNone when there is none.
  [[nodiscard]] int lookup(double u, double v, int window) const;

  /// Index of the point that owns pixel (col, row); kNone when none or outside.
  [[nodiscard]] int at(int col, int row) const;
  [[nodiscard]] int projected_count() const { return static_cast<int>(touched_.size()); }
  [[nodiscard]] const Eigen::Vector2d& pixel(int index) const { return pixels_[static_cast<std::size_t>(index)]; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<int> owner_;     ///< per pixel, row-major
  std::vector<double> depth_;  ///< depth of the owner, per pixel
  std::vector<int> touched_;   ///< pixels with an owner (to clear them cheaply)
  std::vector<Eigen::Vector2d> pixels_;
};

}  // namespace hylivo::hybrid
