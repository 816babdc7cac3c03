#pragma once
// Timestamp association of two trajectories, as evo's associate_trajectories:
// every pose of the shorter trajectory is paired with the nearest-in-time pose
// of the longer one when the two stamps differ by at most max_dt.
#include <vector>

#include <hylivo/common/types.hpp>

namespace hylivo::eval {

struct Associated {
  std::vector<StampedPose> ref;  ///< ref[i] and est[i] form one pair
  std::vector<StampedPose> est;
};

/// Throws hylivo::Error(kBadData) when a trajectory is empty, its stamps are not
/// increasing, or no pair is found within max_dt_s.
Associated associate(const std::vector<StampedPose>& ref, const std::vector<StampedPose>& est,
                     double max_dt_s);

}  // namespace hylivo::eval
