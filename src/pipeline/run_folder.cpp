#include <hylivo/pipeline/run_folder.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <numeric>
#include <thread>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>
#include <hylivo/common/frame_stats_csv.hpp>
#include <hylivo/common/timer.hpp>
#include <hylivo/config/fields.hpp>

namespace hylivo::pipeline {

namespace {
std::FILE* open_for_writing(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    fail(ErrorCode::kIo, "cannot write '{}'; check that the output folder is writable", path.string());
  }
  return f;
}

std::string run_command(const std::string& command) {
  std::string out;
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 256> buf{};
  while (std::fgets(buf.data(), static_cast<int>(buf.size()), pipe) != nullptr) out += buf.data();
  ::pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}
}  // namespace

namespace {
std::filesystem::path created(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) fail(ErrorCode::kIo, "cannot create output folder '{}': {}", dir.string(), ec.message());
  return dir;
}
}  // namespace

RunFolder::RunFolder(const std::filesystem::path& dir)
    : dir_(created(dir)), trajectory_(dir_ / "trajectory.tum"), columns_(kColumnCount) {
  frames_ = open_for_writing(dir_ / "frames.csv");
  const std::string header = frame_stats_csv_header();
  std::fputs(header.c_str(), frames_);
  std::fflush(frames_);
  line_.reserve(4096);
  for (auto& c : columns_) c.reserve(8192);
}

RunFolder::~RunFolder() {
  if (frames_ != nullptr) std::fclose(frames_);
}

void RunFolder::write_config(const Config& config) const {
  std::ofstream out(dir_ / "config.yaml");
  out << "# effective configuration of this run (all keys, defaults included)\n" << config_to_yaml(config);
  if (!out) fail(ErrorCode::kIo, "cannot write '{}'", (dir_ / "config.yaml").string());
}

void RunFolder::on_pose(const StampedPose& pose) { trajectory_.write(pose); }

void RunFolder::on_frame(const FrameStats& stats) {
  line_.clear();
  append_frame_stats_csv(line_, stats);
  std::fwrite(line_.data(), 1, line_.size(), frames_);
  std::fflush(frames_);
  ++steps_;
  if (stats.kind == StepKind::kCamera) ++camera_steps_;
  for (std::size_t i = 0; i < kColumnCount; ++i) {
    if (!std::isnan(stats.values[i])) columns_[i].push_back(stats.values[i]);
  }
}

void RunFolder::enable_map(const Config& config) {
  map_format_ = config.run.map_format;
  map_.reset();
  if (config.run.map != MapMode::kNone) map_ = std::make_unique<MapWorker>(config);
}

void RunFolder::on_scan(const RegisteredScan& scan) {
  if (map_) map_->add(scan);
}

void RunFolder::end_map_scans() noexcept {
  if (!map_) return;
  try {
    (void)map_->finish();
  } catch (...) {
    // the error comes again from write_map()
  }
  map_->on_scan(nullptr);
}

std::string map_file_name(io::PointCloudFormat format) {
  return std::string("map.") + std::string(config::enum_name(format));
}

nlohmann::json RunFolder::write_map() {
  if (!map_) return nullptr;
  Stopwatch sw;
  const MapBuilder& map = map_->finish();
  const io::PointCloud cloud = map.cloud();
  const std::string name = map_file_name(map_format_);
  io::write_point_cloud(dir_ / name, cloud, map_format_);
  const MapStats s = map.stats();
  return {{"file", name},
          {"mode", map.coloured() ? "coloured" : "lidar"},
          {"voxel_m", map.voxel_m()},
          {"points", s.points},
          {"coloured_points", s.coloured_points},
          {"images", s.images},
          {"returns", s.returns},
          {"dropped_returns", s.dropped_returns},
          {"accumulate_s", s.accumulate_ms * 1e-3},
          {"write_s", sw.elapsed_ms() * 1e-3},
          {"memory_mb", s.memory_mb},
          {"warnings", map.warnings()}};
}

ColumnSummary summarize(std::vector<double> values) {
  ColumnSummary s;
  s.count = values.size();
  if (values.empty()) return s;
  std::sort(values.begin(), values.end());
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(values.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, values.size() - 1);
    return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
  };
  s.median = quantile(0.5);
  s.p90 = quantile(0.9);
  s.max = values.back();
  s.mean = std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
  return s;
}

nlohmann::json RunFolder::timing_summary() const {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < kColumnCount; ++i) {
    if (columns_[i].empty()) continue;
    const ColumnSummary s = summarize(columns_[i]);
    out[std::string(kColumnNames[i])] = {{"median", s.median}, {"mean", s.mean}, {"p90", s.p90}, {"max", s.max},
                                         {"count", s.count}};
  }
  return out;
}

void RunFolder::write_summary(const nlohmann::json& summary) const {
  const auto tmp = dir_ / "summary.json.tmp";
  {
    std::ofstream out(tmp);
    out << summary.dump(2) << "\n";
    if (!out) fail(ErrorCode::kIo, "cannot write '{}'", tmp.string());
  }
  std::filesystem::rename(tmp, dir_ / "summary.json");
}

nlohmann::json machine_info() {
  std::array<char, 256> host{};
  ::gethostname(host.data(), host.size() - 1);
  std::string cpu = "unknown";
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  const double mem_gb = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) *
                        static_cast<double>(::sysconf(_SC_PAGE_SIZE)) / (1024.0 * 1024.0 * 1024.0);
  return {{"hostname", host.data()},
          {"cpu", cpu},
          {"cores", std::thread::hardware_concurrency()},
          {"memory_gb", std::round(mem_gb * 10.0) / 10.0}};
}

std::string git_revision() {
  const std::string dir = HYLIVO_SOURCE_DIR;
  const std::string rev = run_command(fmt::format("git -C '{}' rev-parse --short=12 HEAD 2>/dev/null", dir));
  if (rev.empty()) return "unknown";
  const std::string dirty =
      run_command(fmt::format("git -C '{}' status --porcelain --untracked-files=no 2>/dev/null | head -n 1", dir));
  return dirty.empty() ? rev : rev + "-dirty";
}

}  // namespace hylivo::pipeline
