#include <hylivo/eval/association.hpp>

#include <algorithm>
#include <cstdlib>

#include <hylivo/common/error.hpp>

namespace hylivo::eval {
namespace {

void check_increasing(const std::vector<StampedPose>& traj, const char* which) {
  if (traj.empty()) fail(ErrorCode::kBadData, "eval: the {} trajectory is empty", which);
  for (std::size_t i = 1; i < traj.size(); ++i) {
    if (traj[i].stamp <= traj[i - 1].stamp) {
      fail(ErrorCode::kBadData, "eval: {} trajectory stamps do not increase at pose {} ({:.9f} s after {:.9f} s); "
           "sort the file by time and remove duplicates", which, i, to_seconds(traj[i].stamp),
           to_seconds(traj[i - 1].stamp));
    }
  }
}

/// Index of the pose of `traj` nearest in time to t (traj sorted, non-empty).
std::size_t nearest(const std::vector<StampedPose>& traj, TimeNs t) {
  const auto it = std::lower_bound(traj.begin(), traj.end(), t,
                                   [](const StampedPose& p, TimeNs value) { return p.stamp < value; });
  if (it == traj.begin()) return 0;
  if (it == traj.end()) return traj.size() - 1;
  const auto after = static_cast<std::size_t>(it - traj.begin());
  // evo's argmin picks the first of two equally distant stamps: the earlier one.
  return (it->stamp - t) < (t - (it - 1)->stamp) ? after : after - 1;
}

}  // namespace

Associated associate(const std::vector<StampedPose>& ref, const std::vector<StampedPose>& est,
                     double max_dt_s) {
  check_increasing(ref, "reference");
  check_increasing(est, "estimated");
  const bool est_longer = est.size() > ref.size();
  const auto& shorter = est_longer ? ref : est;
  const auto& longer = est_longer ? est : ref;
  const TimeNs max_dt = from_seconds(max_dt_s);
  Associated out;
  for (const StampedPose& p : shorter) {
    const StampedPose& q = longer[nearest(longer, p.stamp)];
    if (std::llabs(q.stamp - p.stamp) > max_dt) continue;
    out.ref.push_back(est_longer ? p : q);
    out.est.push_back(est_longer ? q : p);
  }
  if (out.ref.empty()) {
    fail(ErrorCode::kBadData, "eval: no pose pairs within max_dt = {} s (reference {:.3f}..{:.3f} s, estimate "
         "{:.3f}..{:.3f} s); are both in the same clock and in seconds?", max_dt_s, to_seconds(ref.front().stamp),
         to_seconds(ref.back().stamp), to_seconds(est.front().stamp), to_seconds(est.back().stamp));
  }
  return out;
}

}  // namespace hylivo::eval
