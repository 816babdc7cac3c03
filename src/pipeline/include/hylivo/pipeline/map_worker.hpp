#pragma once
// A MapBuilder on its own thread, so that mapping does not lengthen the
// estimator's steps: add() copies the step's registered returns into a
// recycled buffer and returns; one worker adds the scans in order (the map is
// the same as a MapBuilder's fed directly). At most kDepth scans wait; a
// step that finds the queue full waits for the worker.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <hylivo/pipeline/map_builder.hpp>

namespace hylivo::pipeline {

class MapWorker {
 public:
  /// Called on the worker thread after each scan has been added (the step's
  /// voxels: map.last_scan()).
  using ScanCallback = std::function<void(TimeNs stamp, const MapBuilder& map)>;

  explicit MapWorker(const Config& config);
  ~MapWorker();
  MapWorker(const MapWorker&) = delete;
  MapWorker& operator=(const MapWorker&) = delete;

  void add(const RegisteredScan& scan);
  /// Set before the first add().
  void on_scan(ScanCallback callback) { callback_ = std::move(callback); }
  /// Waits until every scan is in the map, then gives it (for cloud(), stats()).
  /// Rethrows an error of the worker.
  const MapBuilder& finish();

 private:
  struct Job {
    RegisteredScan scan;
    std::vector<Eigen::Vector3f> points;
    std::vector<float> intensity;
    ImageFrame image;
    bool has_image = false;
  };
  static constexpr std::size_t kDepth = 4;
  void run();

  MapBuilder map_;
  ScanCallback callback_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Job> queue_;
  std::vector<Job> spare_;  ///< recycled buffers
  bool busy_ = false, stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace hylivo::pipeline
