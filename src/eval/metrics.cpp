#include <hylivo/eval/metrics.hpp>

#include <cmath>
#include <numbers>

#include <hylivo/common/error.hpp>
#include <hylivo/eval/association.hpp>

namespace hylivo::eval {
namespace {

Eigen::Matrix3Xd positions(const std::vector<StampedPose>& poses, std::size_t count) {
  Eigen::Matrix3Xd out(3, static_cast<Eigen::Index>(count));
  for (std::size_t i = 0; i < count; ++i) out.col(static_cast<Eigen::Index>(i)) = poses[i].p_world_body;
  return out;
}

Sim3 estimate_alignment(const Associated& pairs, const ApeOptions& options) {
  const std::size_t n = options.align_first_n > 0
                            ? std::min(pairs.ref.size(), static_cast<std::size_t>(options.align_first_n))
                            : pairs.ref.size();
  switch (options.alignment) {
    case Alignment::kSe3:
    case Alignment::kSim3:
      return umeyama(positions(pairs.est, n), positions(pairs.ref, n), options.alignment == Alignment::kSim3);
    case Alignment::kOrigin:
      return origin_alignment(pairs.est.front(), pairs.ref.front());
    case Alignment::kNone:
      break;
  }
  return {};
}

double wrap_deg(double a) {
  while (a > 180.0) a -= 360.0;
  while (a <= -180.0) a += 360.0;
  return a;
}

Eigen::Isometry3d to_iso(const StampedPose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p.q_world_body.normalized().toRotationMatrix();
  T.translation() = p.p_world_body;
  return T;
}

double path_step(const std::vector<StampedPose>& poses, std::size_t i) {
  return i == 0 ? 0.0 : (poses[i].p_world_body - poses[i - 1].p_world_body).norm();
}

std::vector<std::size_t> pair_ids(const std::vector<StampedPose>& ref, const RpeOptions& options) {
  std::vector<std::size_t> ids;
  if (options.unit == DeltaUnit::kFrames) {
    const auto step = static_cast<std::size_t>(std::llround(options.delta));
    if (step < 1 || std::abs(options.delta - static_cast<double>(step)) > 1e-9) {
      fail(ErrorCode::kUsage, "eval: an RPE delta in frames must be a positive integer, got {}", options.delta);
    }
    for (std::size_t i = 0; i < ref.size(); i += step) ids.push_back(i);
    return ids;
  }
  if (options.delta <= 0.0) fail(ErrorCode::kUsage, "eval: the RPE delta must be positive, got {} m", options.delta);
  double path = 0.0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    path += path_step(ref, i);
    if (path >= options.delta) {
      ids.push_back(i);
      path = 0.0;
    }
  }
  return ids;
}

}  // namespace

double yaw_deg(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0)) * 180.0 / std::numbers::pi;
}

ApeResult compute_ape(const std::vector<StampedPose>& ref, const std::vector<StampedPose>& est,
                      const ApeOptions& options) {
  const Associated pairs = associate(ref, est, options.max_dt_s);
  ApeResult out;
  out.alignment = estimate_alignment(pairs, options);
  out.ref = pairs.ref;
  out.est_aligned.reserve(pairs.est.size());
  out.errors.reserve(pairs.est.size());
  out.yaw_errors_deg.reserve(pairs.est.size());
  for (std::size_t i = 0; i < pairs.est.size(); ++i) {
    const StampedPose aligned = out.alignment.apply(pairs.est[i]);
    out.errors.push_back((aligned.p_world_body - pairs.ref[i].p_world_body).norm());
    out.yaw_errors_deg.push_back(wrap_deg(yaw_deg(aligned.q_world_body) - yaw_deg(pairs.ref[i].q_world_body)));
    out.est_aligned.push_back(aligned);
  }
  out.stats = compute_stats(out.errors);
  return out;
}

DeltaUnit parse_delta_unit(const std::string& name) {
  for (const auto& [value, text] : enum_names(DeltaUnit{})) {
    if (name == text) return value;
  }
  fail(ErrorCode::kUsage, "eval: unknown RPE delta unit '{}' (use m or frames)", name);
}

RpeResult compute_rpe(const std::vector<StampedPose>& ref, const std::vector<StampedPose>& est,
                      const RpeOptions& options) {
  const Associated pairs = associate(ref, est, options.max_dt_s);
  const std::vector<std::size_t> ids = pair_ids(pairs.ref, options);
  RpeResult out;
  std::vector<double> trans;
  std::vector<double> rot;
  for (std::size_t k = 0; k + 1 < ids.size(); ++k) {
    const std::size_t i = ids[k];
    const std::size_t j = ids[k + 1];
    const Eigen::Isometry3d d_ref = to_iso(pairs.ref[i]).inverse() * to_iso(pairs.ref[j]);
    const Eigen::Isometry3d d_est = to_iso(pairs.est[i]).inverse() * to_iso(pairs.est[j]);
    const Eigen::Isometry3d E = d_ref.inverse() * d_est;
    trans.push_back(E.translation().norm());
    rot.push_back(Eigen::AngleAxisd(E.linear()).angle() * 180.0 / std::numbers::pi);
    out.pairs.emplace_back(i, j);
  }
  if (out.pairs.empty()) {
    fail(ErrorCode::kBadData, "eval: RPE delta = {} {} gives no pose pair ({} associated poses); use a smaller delta",
         options.delta, options.unit == DeltaUnit::kMeters ? "m" : "frames", pairs.ref.size());
  }
  out.translation = compute_stats(trans);
  out.rotation_deg = compute_stats(rot);
  return out;
}

}  // namespace hylivo::eval
