#include <hylivo/eval/alignment.hpp>

#include <Eigen/SVD>

#include <hylivo/common/error.hpp>

namespace hylivo::eval {

Alignment parse_alignment(const std::string& name) {
  for (const auto& [value, text] : enum_names(Alignment{})) {
    if (name == text) return value;
  }
  fail(ErrorCode::kUsage, "eval: unknown alignment '{}' (use se3, sim3, origin or none)", name);
}

const char* alignment_name(Alignment a) {
  for (const auto& [value, text] : enum_names(Alignment{})) {
    if (a == value) return text;
  }
  return "?";
}

StampedPose Sim3::apply(const StampedPose& pose) const {
  StampedPose out = pose;
  out.p_world_body = apply(pose.p_world_body);
  out.q_world_body = Eigen::Quaterniond(R * pose.q_world_body.toRotationMatrix()).normalized();
  return out;
}

// Umeyama (1991), eqs. (34)-(42): centre both point sets, SVD of their
// cross-covariance, reflection guard S, scale from the singular values.
Sim3 umeyama(const Eigen::Matrix3Xd& est, const Eigen::Matrix3Xd& ref, bool with_scale) {
  if (est.cols() != ref.cols()) {
    fail(ErrorCode::kInternal, "eval: umeyama got {} and {} points", est.cols(), ref.cols());
  }
  if (est.cols() < 3) {
    fail(ErrorCode::kBadData, "eval: alignment needs at least 3 associated poses, got {} "
         "(check the time stamps or --max-dt)", est.cols());
  }
  const double n = static_cast<double>(est.cols());
  const Eigen::Vector3d mean_x = est.rowwise().mean();
  const Eigen::Vector3d mean_y = ref.rowwise().mean();
  const Eigen::Matrix3Xd xc = est.colwise() - mean_x;
  const Eigen::Matrix3Xd yc = ref.colwise() - mean_y;
  const double sigma_x = xc.colwise().squaredNorm().sum() / n;
  const Eigen::Matrix3d cov = yc * xc.transpose() / n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d d = svd.singularValues();
  const double eps = 1e-12 * std::max(1.0, d(0));
  if (d(1) <= eps) {
    fail(ErrorCode::kBadData, "eval: degenerate trajectory (all associated positions on a line or a point); "
         "Umeyama alignment is not possible, use --align origin or none");
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) S(2, 2) = -1.0;
  Sim3 T;
  T.R = svd.matrixU() * S * svd.matrixV().transpose();
  T.s = with_scale ? (d.asDiagonal() * S).trace() / sigma_x : 1.0;
  T.t = mean_y - T.s * T.R * mean_x;
  return T;
}

Sim3 origin_alignment(const StampedPose& est_first, const StampedPose& ref_first) {
  Sim3 T;
  T.R = ref_first.q_world_body.toRotationMatrix() * est_first.q_world_body.toRotationMatrix().transpose();
  T.t = ref_first.p_world_body - T.R * est_first.p_world_body;
  return T;
}

}  // namespace hylivo::eval
