#pragma once
// Interpretation of a PointCloud2 per-point time field (internal to io).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include <hylivo/common/calibration.hpp>
#include <hylivo/common/types.hpp>

namespace hylivo::io::detail {

/// Turns a per-point time value into ns relative to the header stamp.
/// Auto rules: integer fields are ns (Ouster `t`, Livox `offset_time`), float
/// fields are seconds (Velodyne `time`, Hesai `timestamp`); a value above 1e6 s
/// (an epoch time) is absolute, otherwise relative.
class PointTimeDecoder {
 public:
  PointTimeDecoder(const LidarCalibration& calib, std::uint8_t datatype) {
    const bool is_float = datatype == 7 || datatype == 8;
    PointTimeUnit unit = calib.time_unit;
    if (unit == PointTimeUnit::kAuto) unit = is_float ? PointTimeUnit::kSeconds : PointTimeUnit::kNanoseconds;
    switch (unit) {
      case PointTimeUnit::kSeconds: seconds_per_unit_ = 1.0; break;
      case PointTimeUnit::kMilliseconds: seconds_per_unit_ = 1e-3; break;
      case PointTimeUnit::kMicroseconds: seconds_per_unit_ = 1e-6; break;
      default: seconds_per_unit_ = 1e-9; break;
    }
    reference_ = calib.time_reference;
  }

  [[nodiscard]] std::int32_t offset_ns(double value, TimeNs stamp) const {
    const double seconds = value * seconds_per_unit_;
    bool absolute = reference_ == PointTimeReference::kAbsolute;
    if (reference_ == PointTimeReference::kAuto) absolute = std::abs(seconds) > 1e6;
    double offset_s = seconds;
    if (absolute) {
      // split the stamp to keep double precision near epoch times
      const double stamp_s = static_cast<double>(stamp / kNsPerSec);
      offset_s = (seconds - stamp_s) - static_cast<double>(stamp % kNsPerSec) * 1e-9;
    }
    const double ns = std::clamp(offset_s * 1e9, -1.0e9, 1.0e9);  // a sweep lasts far less than 1 s
    return static_cast<std::int32_t>(std::llround(ns));
  }

 private:
  double seconds_per_unit_ = 1e-9;
  PointTimeReference reference_ = PointTimeReference::kAuto;
};

/// Moves the scan stamp to the earliest point when some offsets are negative
/// (drivers that stamp the end of a sweep), so that all offsets are >= 0.
inline void rebase_to_earliest(LidarScan& scan) {
  if (scan.points.empty()) return;
  std::int64_t min_offset = 0;
  for (const auto& p : scan.points) min_offset = std::min<std::int64_t>(min_offset, p.offset_ns);
  if (min_offset >= 0) return;
  scan.stamp += min_offset;
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  for (auto& p : scan.points) p.offset_ns = static_cast<std::int32_t>(std::min(p.offset_ns - min_offset, kMax));
}

}  // namespace hylivo::io::detail
