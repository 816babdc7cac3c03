#pragma once
// The output folder of one `hylivo run` (format: docs/run_folder.md).
// trajectory.tum and frames.csv are streamed and flushed row by row, so an
// interrupted or failed run keeps everything estimated until then.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <hylivo/common/frame_stats.hpp>
#include <hylivo/io/trajectory_io.hpp>
#include <hylivo/pipeline/config.hpp>
#include <hylivo/pipeline/map_worker.hpp>
#include <hylivo/pipeline/output_sink.hpp>

namespace hylivo::pipeline {

/// Order statistics of one frames.csv column over a run.
struct ColumnSummary {
  double median = 0, mean = 0, p90 = 0, max = 0;
  std::size_t count = 0;
};

class RunFolder final : public OutputSink {
 public:
  /// Creates `dir` (and parents); throws Error(kIo) when it cannot.
  explicit RunFolder(const std::filesystem::path& dir);
  ~RunFolder() override;
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  void write_config(const Config& config) const;
  void on_pose(const StampedPose& pose) override;
  void on_frame(const FrameStats& stats) override;

  /// Accumulates the map of run.map (nothing for `none`) from the scans of the
  /// run, on its own thread (MapWorker).
  void enable_map(const Config& config);
  [[nodiscard]] bool wants_scans() const override { return map_ != nullptr; }
  void on_scan(const RegisteredScan& scan) override;
  /// Writes map.ply / map.pcd (when enabled) and returns the summary.json
  /// entry (null without a map). Throws Error(kIo) when it cannot write.
  nlohmann::json write_map();
  /// Whether a map is accumulated (run.map is not none).
  [[nodiscard]] bool has_map() const { return map_ != nullptr; }
  /// Called on the map's thread with each step's voxels (before the first scan; needs has_map()).
  void on_map_scan(MapWorker::ScanCallback callback) { map_->on_scan(std::move(callback)); }
  /// Waits for the map to take every scan so far, then drops the callback
  /// (its owner goes away; no scan may come after).
  void end_map_scans() noexcept;

  [[nodiscard]] std::size_t steps() const { return steps_; }
  [[nodiscard]] std::size_t camera_steps() const { return camera_steps_; }
  /// Median/mean/p90/max of every column that was filled at least once.
  [[nodiscard]] nlohmann::json timing_summary() const;
  /// Writes summary.json atomically (write to a temporary file, then rename).
  void write_summary(const nlohmann::json& summary) const;

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
  io::TumWriter trajectory_;
  std::FILE* frames_ = nullptr;
  std::string line_;
  std::vector<std::vector<double>> columns_;
  std::size_t steps_ = 0;
  std::size_t camera_steps_ = 0;
  std::unique_ptr<MapWorker> map_;
  io::PointCloudFormat map_format_ = io::PointCloudFormat::kPly;
};

/// File name of the map in a run folder: map.ply or map.pcd.
std::string map_file_name(io::PointCloudFormat format);

/// Order statistics of a sample (empty → count 0).
ColumnSummary summarize(std::vector<double> values);

/// hostname, cpu model, cores, memory of this machine.
nlohmann::json machine_info();
/// `git describe`-like revision of the source tree ("unknown" if not a git checkout).
std::string git_revision();

}  // namespace hylivo::pipeline
