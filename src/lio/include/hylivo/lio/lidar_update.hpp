#pragma once
// The LiDAR measurement model of the iterated update (DESIGN.md §4): for each
// downsampled point p (IMU frame at the update time, covariance Σ_b)
//   p_w = R p + t,  residual r = nᵀ(p_w − q)  (plane n, q from the voxel map),
//   H = [−nᵀ R [p]×, nᵀ] on (δθ, δp),  σ² = J Σ_plane Jᵀ + nᵀ R Σ_b Rᵀ n,
// accepted within `sigma_num` σ (gating with the pose uncertainty added, and σ
// never below `gate_min_sigma`) and 3 plane radii; points are re-associated at
// every iteration. The per-point
// work runs on TBB over fixed chunks that are reduced in index order, so the
// sum does not depend on the thread schedule.
#include <vector>

#include <Eigen/Core>

#include <hylivo/lio/iterated_update.hpp>
#include <hylivo/lio/plane.hpp>
#include <hylivo/lio/voxel_map.hpp>

namespace hylivo::lio {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Residual and Jacobian of one point against one plane at state x.
struct PointResidual {
  double r = 0.0;                                    ///< signed distance
  Eigen::Matrix<double, 1, 6> H = Eigen::Matrix<double, 1, 6>::Zero();  ///< ∂r/∂(δθ, δp)
};
PointResidual point_to_plane(const State& x, const Eigen::Vector3d& p_body, const Plane& plane);

class LidarMeasurement {
 public:
  /// Sets the scan to use (IMU frame points and covariances; the vectors must
  /// outlive the update).
  void set_scan(const std::vector<Eigen::Vector3d>& points_body, const std::vector<Eigen::Matrix3d>& cov_body);
  /// Lower bound (m) of the residual σ used for gating. The point and pose
  /// covariances leave out errors of the prediction, undistortion and map; a
  /// gate narrower than those truncates the residuals towards the prior and
  /// the estimate drifts with it.
  void set_gate_min_sigma(double sigma_m) { gate_floor_var_ = sigma_m * sigma_m; }
  /// Multiplies every residual variance in the weights (not in the gate):
  /// points on one plane share its error and the scan's undistortion error,
  /// so weighting them as independent over-states the LiDAR information.
  void set_variance_scale(double scale) { variance_scale_ = scale; }
  /// Per-plane scale: a point's variance is multiplied by the number of this
  /// scan's points matched to its plane (at most the variance scale), so that a
  /// plane counts as one observation however many points fall on it, and small
  /// structures seen by few points keep their weight.
  void set_scale_by_plane_points(bool on) { per_plane_ = on; }
  /// The MeasurementModel: associates and fills the normal equations at x.
  bool operator()(const State& x, const VoxelMap& map, double sigma_num, NormalEquations& eq);

  /// Results of the last evaluation: per point world position, matched flag, normal.
  [[nodiscard]] const std::vector<Eigen::Vector3d>& points_world() const { return world_; }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& normals_world() const { return normals_; }
  [[nodiscard]] const std::vector<unsigned char>& on_plane() const { return matched_; }
  /// LiDAR information on (δθ, δp) of the last evaluation.
  [[nodiscard]] const Matrix6d& information() const { return info_; }

 private:
  struct Chunk {
    Matrix6d HtH;
    Vector6d Htz;
    int count;
    double cost;
  };
  void evaluate_point(const State& x, const VoxelMap& map, double sigma_num, std::size_t i);
  void count_plane_points();
  struct Residual {
    const Plane* plane = nullptr;  ///< null: no match
    double r = 0.0;
    double variance = 0.0;
    Eigen::Matrix<double, 1, 6> H = Eigen::Matrix<double, 1, 6>::Zero();
  };
  struct Slot {
    const Plane* plane = nullptr;
    int count = 0;
  };

  const std::vector<Eigen::Vector3d>* body_ = nullptr;
  const std::vector<Eigen::Matrix3d>* cov_ = nullptr;
  std::vector<Eigen::Vector3d> world_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<unsigned char> matched_;
  std::vector<VoxelMap::MatchCache> cache_;
  std::vector<Chunk> chunks_;
  std::vector<Residual> residuals_;
  std::vector<int> plane_points_;  ///< per point: scan points matched to its plane
  std::vector<Slot> table_;        ///< open addressing, plane -> count
  bool per_plane_ = false;
  double gate_floor_var_ = 0.0;
  double variance_scale_ = 1.0;
  Matrix6d info_ = Matrix6d::Zero();
};

}  // namespace hylivo::lio
