#pragma once
// Geometric validation of 2D-3D correspondences (../shared/DESIGN.md §6 step 3):
// RANSAC on the reprojection error under the predicted (post-LIO) camera pose.
//
// Keypoints are given on the normalised image plane (undistorted, z = 1) and
// residuals are measured in pixels, r = (fx·(x/z − u), fy·(y/z − v)) with
// (x, y, z) = R_cam_world·p + t_cam_world. The predicted pose is the first
// hypothesis; every further hypothesis is the predicted pose refined
// (Gauss-Newton) on a random minimal set of 3 correspondences and must stay
// within a bounded correction of the prediction (the LiDAR posterior is
// trusted to that level). Hypotheses are scored by MSAC (Σ min(r², th²));
// the best one is refined on its inliers and the inliers re-classified.
// Deterministic: the sampler is seeded from the options at every call.
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace hylivo::hybrid {

struct CameraPose {
  Eigen::Matrix3d R_cam_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_cam_world = Eigen::Vector3d::Zero();
};

struct PoseRansacOptions {
  double fx = 1.0;                  ///< focal lengths that turn normalised residuals into pixels
  double fy = 1.0;
  double threshold_px = 4.0;        ///< inlier reprojection error
  int max_iterations = 100;         ///< hypotheses at most (the prediction included)
  double confidence = 0.999;        ///< adaptive early stop
  std::uint32_t seed = 42;
  double max_correction_m = 0.3;    ///< camera-centre shift of a hypothesis from the prediction
  double max_correction_rad = 0.0873;
};

struct PoseRansacResult {
  CameraPose pose;          ///< best hypothesis refined on its inliers
  int inliers = 0;
  int hypotheses = 0;       ///< evaluated hypotheses (the prediction included)
  bool prediction_best = false;  ///< the unrefined prediction scored best
  double inlier_rms_px = 0.0;    ///< RMS reprojection error of the inliers under `pose`
};

class PoseRansac {
 public:
  explicit PoseRansac(const PoseRansacOptions& options = {});
  void set_options(const PoseRansacOptions& options) { options_ = options; }
  [[nodiscard]] const PoseRansacOptions& options() const { return options_; }

  /// Classifies each correspondence (points_world[i], normalized[i]); `inlier`
  /// is resized to the input size (1 = inlier). Fewer than 3 correspondences:
  /// only the prediction is tested. Throws hylivo::Error(kBadData) when the
  /// two inputs differ in size.
  PoseRansacResult run(const CameraPose& predicted, const std::vector<Eigen::Vector3d>& points_world,
                       const std::vector<Eigen::Vector2d>& normalized, std::vector<unsigned char>& inlier);

  /// Squared reprojection error in px² (infinite behind the camera).
  [[nodiscard]] double squared_error(const CameraPose& pose, const Eigen::Vector3d& p_world,
                                     const Eigen::Vector2d& normalized) const;

 private:
  double score(const CameraPose& pose, const std::vector<Eigen::Vector3d>& points,
               const std::vector<Eigen::Vector2d>& normalized, int& inliers) const;
  /// Gauss-Newton refinement of `pose` on the correspondences listed in `subset`.
  bool refine(CameraPose& pose, const std::vector<int>& subset, const std::vector<Eigen::Vector3d>& points,
              const std::vector<Eigen::Vector2d>& normalized, int iterations) const;
  [[nodiscard]] bool within_bounds(const CameraPose& predicted, const CameraPose& pose) const;
  void sample(int n, std::mt19937& rng);

  PoseRansacOptions options_;
  std::vector<int> subset_;
  std::vector<int> inlier_index_;
};

/// Number of RANSAC iterations for `confidence` at an inlier ratio, minimal set 3.
int ransac_iterations_needed(double inlier_ratio, double confidence, int max_iterations);

}  // namespace hylivo::hybrid
