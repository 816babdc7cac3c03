#include <hylivo/hybrid/pose_ransac.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include <hylivo/common/error.hpp>
#include <hylivo/common/so3.hpp>

namespace hylivo::hybrid {

namespace {

constexpr int kMinimalSet = 3;
constexpr double kMinDepth = 1e-3;
constexpr int kMinimalRefineIterations = 6;
constexpr int kFinalRefineIterations = 5;

Eigen::Vector3d camera_centre(const CameraPose& pose) { return -pose.R_cam_world.transpose() * pose.t_cam_world; }

}  // namespace

int ransac_iterations_needed(double inlier_ratio, double confidence, int max_iterations) {
  const double w = std::clamp(inlier_ratio, 0.0, 1.0);
  const double p_good = w * w * w;
  if (p_good >= 1.0 - 1e-12) return 1;
  if (p_good <= 1e-12) return max_iterations;
  const double n = std::log(1.0 - confidence) / std::log(1.0 - p_good);
  if (!std::isfinite(n) || n >= max_iterations) return max_iterations;
  return std::max(1, static_cast<int>(std::ceil(n)));
}

PoseRansac::PoseRansac(const PoseRansacOptions& options) : options_(options) {
  subset_.reserve(kMinimalSet);
}

double PoseRansac::squared_error(const CameraPose& pose, const Eigen::Vector3d& p_world,
                                 const Eigen::Vector2d& normalized) const {
  const Eigen::Vector3d pc = pose.R_cam_world * p_world + pose.t_cam_world;
  if (pc.z() < kMinDepth) return std::numeric_limits<double>::infinity();
  const double ex = options_.fx * (pc.x() / pc.z() - normalized.x());
  const double ey = options_.fy * (pc.y() / pc.z() - normalized.y());
  return ex * ex + ey * ey;
}

double PoseRansac::score(const CameraPose& pose, const std::vector<Eigen::Vector3d>& points,
                         const std::vector<Eigen::Vector2d>& normalized, int& inliers) const {
  const double th2 = options_.threshold_px * options_.threshold_px;
  double cost = 0.0;
  inliers = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double e2 = squared_error(pose, points[i], normalized[i]);
    if (e2 <= th2) {
      ++inliers;
      cost += e2;
    } else {
      cost += th2;
    }
  }
  return cost;
}

bool PoseRansac::refine(CameraPose& pose, const std::vector<int>& subset,
                        const std::vector<Eigen::Vector3d>& points,
                        const std::vector<Eigen::Vector2d>& normalized, int iterations) const {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  for (int it = 0; it < iterations; ++it) {
    Mat6 H = Mat6::Zero();
    Vec6 b = Vec6::Zero();
    for (const int i : subset) {
      const Eigen::Vector3d pr = pose.R_cam_world * points[i];
      const Eigen::Vector3d pc = pr + pose.t_cam_world;
      if (pc.z() < kMinDepth) return false;
      const double iz = 1.0 / pc.z();
      Eigen::Matrix<double, 2, 3> dproj;
      dproj << options_.fx * iz, 0.0, -options_.fx * pc.x() * iz * iz,  //
          0.0, options_.fy * iz, -options_.fy * pc.y() * iz * iz;
      Eigen::Matrix<double, 3, 6> dpc;  // left perturbation: R <- Exp(dθ) R, t <- t + dt
      dpc << -so3::hat(pr), Eigen::Matrix3d::Identity();
      const Eigen::Matrix<double, 2, 6> J = dproj * dpc;
      const Eigen::Vector2d r(options_.fx * (pc.x() * iz - normalized[i].x()),
                              options_.fy * (pc.y() * iz - normalized[i].y()));
      H.noalias() += J.transpose() * J;
      b.noalias() -= J.transpose() * r;
    }
    H.diagonal().array() += 1e-6 * (1.0 + H.diagonal().maxCoeff());
    const Vec6 delta = H.ldlt().solve(b);
    if (!delta.allFinite()) return false;
    pose.R_cam_world = so3::exp(delta.head<3>()) * pose.R_cam_world;
    pose.t_cam_world += delta.tail<3>();
    if (delta.head<3>().norm() < 1e-9 && delta.tail<3>().norm() < 1e-9) break;
  }
  return true;
}

bool PoseRansac::within_bounds(const CameraPose& predicted, const CameraPose& pose) const {
  const double shift = (camera_centre(pose) - camera_centre(predicted)).norm();
  const double angle = so3::log(pose.R_cam_world * predicted.R_cam_world.transpose()).norm();
  return shift <= options_.max_correction_m && angle <= options_.max_correction_rad;
}

void PoseRansac::sample(int n, std::mt19937& rng) {
  subset_.clear();
  while (static_cast<int>(subset_.size()) < kMinimalSet) {
    const int i = static_cast<int>(rng() % static_cast<std::uint32_t>(n));
    if (std::find(subset_.begin(), subset_.end(), i) == subset_.end()) subset_.push_back(i);
  }
}

PoseRansacResult PoseRansac::run(const CameraPose& predicted, const std::vector<Eigen::Vector3d>& points_world,
                                 const std::vector<Eigen::Vector2d>& normalized,
                                 std::vector<unsigned char>& inlier) {
  if (points_world.size() != normalized.size()) {
    fail(ErrorCode::kBadData, "hybrid RANSAC: {} 3D points but {} keypoints; pass one keypoint per point",
         points_world.size(), normalized.size());
  }
  const int n = static_cast<int>(points_world.size());
  PoseRansacResult result;
  result.pose = predicted;
  result.hypotheses = 1;
  result.prediction_best = true;
  double best_cost = score(predicted, points_world, normalized, result.inliers);
  std::mt19937 rng(options_.seed);
  int needed = n >= kMinimalSet ? ransac_iterations_needed(static_cast<double>(result.inliers) / n,
                                                           options_.confidence, options_.max_iterations)
                                : 1;
  for (int it = 1; it < needed && n >= kMinimalSet; ++it) {
    sample(n, rng);
    ++result.hypotheses;
    CameraPose hypothesis = predicted;
    if (!refine(hypothesis, subset_, points_world, normalized, kMinimalRefineIterations)) continue;
    if (!within_bounds(predicted, hypothesis)) continue;
    int inliers = 0;
    const double cost = score(hypothesis, points_world, normalized, inliers);
    if (cost < best_cost) {
      best_cost = cost;
      result.pose = hypothesis;
      result.inliers = inliers;
      result.prediction_best = false;
      needed = ransac_iterations_needed(static_cast<double>(inliers) / n, options_.confidence,
                                        options_.max_iterations);
    }
  }
  const double th2 = options_.threshold_px * options_.threshold_px;
  auto classify = [&](const CameraPose& pose) {
    inlier_index_.clear();
    for (int i = 0; i < n; ++i) {
      if (squared_error(pose, points_world[i], normalized[i]) <= th2) inlier_index_.push_back(i);
    }
  };
  classify(result.pose);
  if (static_cast<int>(inlier_index_.size()) >= kMinimalSet) {
    CameraPose refined = result.pose;
    if (refine(refined, inlier_index_, points_world, normalized, kFinalRefineIterations) &&
        within_bounds(predicted, refined)) {
      int inliers = 0;
      const double cost = score(refined, points_world, normalized, inliers);
      if (cost <= best_cost) {
        result.pose = refined;
        classify(refined);
      }
    }
  }
  inlier.assign(static_cast<std::size_t>(n), 0);
  double sum2 = 0.0;
  for (const int i : inlier_index_) {
    inlier[static_cast<std::size_t>(i)] = 1;
    sum2 += squared_error(result.pose, points_world[i], normalized[i]);
  }
  result.inliers = static_cast<int>(inlier_index_.size());
  result.inlier_rms_px = result.inliers > 0 ? std::sqrt(sum2 / result.inliers) : 0.0;
  return result;
}

}  // namespace hylivo::hybrid
