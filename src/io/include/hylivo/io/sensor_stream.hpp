#pragma once
// Time-ordered sensor messages from one bag or several bags played in sequence,
// decoded into plain structs. The single input path of `hylivo run`, shared by
// real datasets and the simulator's bags.
#include <filesystem>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include <hylivo/common/calibration.hpp>
#include <hylivo/common/types.hpp>
#include <hylivo/io/bag_reader.hpp>

namespace hylivo::io {

using SensorMessage = std::variant<ImuSample, LidarScan, ImageFrame>;

struct StreamOptions {
  double start_skip_s = 0.0;  ///< skip this much from the start of the first bag
  double duration_s = 0.0;    ///< stop after this long (0: everything)
  bool camera = true;         ///< false: do not decode images (LIO-only)
  /// Data problems that can be skipped (time going backwards, duplicates, time
  /// jumps, empty scans, malformed single messages) are warnings by default;
  /// strict turns them into hylivo::Error(kBadData).
  bool strict = false;
  double max_gap_s = 1.0;     ///< a larger gap between messages of one topic is a time jump
  BagReadOptions reader{};    ///< read-ahead threads and window (same messages for any thread count)
};

class SensorStream {
 public:
  /// Opens the bags and checks the configured topics and their message types
  /// (throws hylivo::Error with kFileNotFound / kBadBag / kTopic / kUnsupported).
  SensorStream(const std::vector<std::filesystem::path>& bags, const SensorConfig& sensors,
               const StreamOptions& options = {});
  ~SensorStream();
  SensorStream(const SensorStream&) = delete;
  SensorStream& operator=(const SensorStream&) = delete;

  /// Next message in receive-time order; false at the end (or at damage in a
  /// truncated bag, after a warning). Throws hylivo::Error on bad data that
  /// cannot be skipped.
  bool next(SensorMessage& out);

  [[nodiscard]] TimeNs start_time() const;  ///< first message time (after the skip)
  [[nodiscard]] TimeNs end_time() const;    ///< last message time
  /// Warnings collected so far (damaged chunks, skipped duplicates, ...).
  [[nodiscard]] const std::vector<std::string>& warnings() const;
  /// Messages delivered so far per kind, and points dropped as NaN/Inf.
  struct Counts {
    std::size_t imu = 0, lidar = 0, camera = 0, skipped = 0, nonfinite_points = 0;
  };
  [[nodiscard]] Counts counts() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hylivo::io
