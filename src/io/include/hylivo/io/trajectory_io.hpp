#pragma once
// Trajectory files: ground-truth readers (TUM, Newer College CSV, SubT-MRS CSV,
// MARS-LVIG RTK NavSatFix from bags) and the streamed TUM writer of `hylivo run`.
#include <array>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <hylivo/common/types.hpp>

namespace hylivo::io {

enum class TrajectoryFormat { kTum, kNewerCollege, kSubtMrs };
constexpr auto enum_names(TrajectoryFormat) {
  return std::array{std::pair{TrajectoryFormat::kTum, "tum"},
                    std::pair{TrajectoryFormat::kNewerCollege, "newer_college"},
                    std::pair{TrajectoryFormat::kSubtMrs, "subt_mrs"}};
}

/// Reads a trajectory file. Throws hylivo::Error: kFileNotFound (missing file),
/// kBadData (malformed line N, NaN/Inf, time going backwards, no poses).
/// Quaternions are normalised.
///  - TUM: `t x y z qx qy qz qw` (seconds), '#' comments, blank lines ignored;
///  - Newer College: CSV `sec, nsec, x, y, z, qx, qy, qz, qw` after a header line;
///  - SubT-MRS: CSV header row, then `timestamp_ns, x, y, z, qx, qy, qz, qw`.
std::vector<StampedPose> read_trajectory(const std::filesystem::path& path, TrajectoryFormat format);

/// Translation-only trajectory from sensor_msgs/NavSatFix messages on `topic`
/// of the bags (played in sequence), in a local ENU frame anchored at the first
/// fix (WGS84 -> ECEF -> ENU). Fixes with status -1 (no fix) or NaN are skipped.
/// Rotations are identity (not available).
std::vector<StampedPose> read_navsatfix_enu(const std::vector<std::filesystem::path>& bags,
                                            const std::string& topic);

/// WGS84 geodetic (degrees, metres) -> ECEF (metres).
Eigen::Vector3d geodetic_to_ecef(double lat_deg, double lon_deg, double alt_m);
/// ECEF point -> local ENU coordinates at the reference geodetic origin.
Eigen::Vector3d ecef_to_enu(const Eigen::Vector3d& ecef, double lat0_deg, double lon0_deg, double alt0_m);

/// Streams poses to a TUM file, one flushed line per pose (a crash loses
/// nothing written): `stamp_s x y z qx qy qz qw` with 9 decimals for the stamp.
class TumWriter {
 public:
  /// Creates/truncates the file (throws kIo when it cannot be opened).
  explicit TumWriter(const std::filesystem::path& path);
  void write(const StampedPose& pose);
  [[nodiscard]] std::size_t count() const { return count_; }

 private:
  std::filesystem::path path_;
  std::ofstream out_;
  std::size_t count_ = 0;
};

/// Formats one TUM line (without newline).
std::string format_tum_line(const StampedPose& pose);

}  // namespace hylivo::io
