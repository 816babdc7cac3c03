#include <hylivo/eval/resource_sampler.hpp>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <limits>
#include <mutex>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include <hylivo/common/error.hpp>

#include "nvml.hpp"

namespace hylivo::eval {

double process_cpu_seconds() {
  std::ifstream in("/proc/self/stat");
  std::string line;
  if (!std::getline(in, line)) return 0.0;
  // Field 2 (comm) may contain spaces: parse after the last ')'. utime and
  // stime are fields 14 and 15, i.e. the 12th and 13th after the state field.
  const auto close = line.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream rest(line.substr(close + 2));
  std::string field;
  double utime = 0.0;
  double stime = 0.0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double process_rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stod(line.substr(6)) / 1024.0;  // kB
  }
  return 0.0;
}

struct ResourceSampler::Impl {
  std::filesystem::path path;
  std::chrono::duration<double> period;
  std::FILE* file = nullptr;
  std::thread thread;
  std::mutex mutex;
  std::condition_variable wake;
  bool stop_requested = false;
  std::unique_ptr<detail::Nvml> nvml;
  std::chrono::steady_clock::time_point t0;
  double last_cpu_s = 0.0;
  double last_t_s = 0.0;
  ResourceSummary summary;
  double sum_cpu = 0.0, sum_rss = 0.0, sum_gpu = 0.0;
  std::size_t gpu_samples = 0;

  ResourceSample sample() {
    ResourceSample s;
    s.t_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu_s = process_cpu_seconds();
    const double dt = s.t_s - last_t_s;
    s.cpu_percent = dt > 0.0 ? 100.0 * (cpu_s - last_cpu_s) / dt : 0.0;
    last_cpu_s = cpu_s;
    last_t_s = s.t_s;
    s.rss_mb = process_rss_mb();
    s.gpu_util_percent = std::numeric_limits<double>::quiet_NaN();
    s.gpu_mem_mb = std::numeric_limits<double>::quiet_NaN();
    if (nvml && !nvml->query(s.gpu_util_percent, s.gpu_mem_mb)) {
      s.gpu_util_percent = s.gpu_mem_mb = std::numeric_limits<double>::quiet_NaN();
    }
    return s;
  }

  void record(const ResourceSample& s) {
    ++summary.samples;
    sum_cpu += s.cpu_percent;
    sum_rss += s.rss_mb;
    summary.peak_cpu_percent = std::max(summary.peak_cpu_percent, s.cpu_percent);
    summary.peak_rss_mb = std::max(summary.peak_rss_mb, s.rss_mb);
    if (!std::isnan(s.gpu_mem_mb)) {
      ++gpu_samples;
      sum_gpu += s.gpu_util_percent;
      summary.peak_gpu_mem_mb = std::max(summary.peak_gpu_mem_mb, s.gpu_mem_mb);
    }
    if (std::isnan(s.gpu_mem_mb)) {
      fmt::print(file, "{:.3f},{:.1f},{:.1f},,\n", s.t_s, s.cpu_percent, s.rss_mb);
    } else {
      fmt::print(file, "{:.3f},{:.1f},{:.1f},{:.1f},{:.1f}\n", s.t_s, s.cpu_percent, s.rss_mb, s.gpu_util_percent,
                 s.gpu_mem_mb);
    }
    std::fflush(file);
  }

  void loop() {
    std::unique_lock lock(mutex);
    while (!wake.wait_for(lock, period, [this] { return stop_requested; })) {
      record(sample());
    }
    record(sample());
  }
};

ResourceSampler::ResourceSampler(std::filesystem::path csv_path, double rate_hz) : impl_(std::make_unique<Impl>()) {
  if (!(rate_hz > 0.0)) fail(ErrorCode::kUsage, "resources: sampling rate must be positive, got {}", rate_hz);
  impl_->path = std::move(csv_path);
  impl_->period = std::chrono::duration<double>(1.0 / rate_hz);
}

ResourceSampler::~ResourceSampler() {
  if (impl_->thread.joinable()) stop();
}

void ResourceSampler::start() {
  if (impl_->thread.joinable()) fail(ErrorCode::kInternal, "resources: sampler already started");
  impl_->file = std::fopen(impl_->path.c_str(), "w");
  if (impl_->file == nullptr) {
    fail(ErrorCode::kIo, "resources: cannot write '{}'; check the output folder exists and is writable",
         impl_->path.string());
  }
  std::fputs("t_s,cpu_percent,rss_mb,gpu_util_percent,gpu_mem_mb\n", impl_->file);
  impl_->nvml = detail::Nvml::open();
  impl_->summary = {};
  impl_->summary.gpu_available = impl_->nvml != nullptr;
  impl_->stop_requested = false;
  impl_->t0 = std::chrono::steady_clock::now();
  impl_->last_t_s = 0.0;
  impl_->last_cpu_s = process_cpu_seconds();
  impl_->thread = std::thread([this] { impl_->loop(); });
}

ResourceSummary ResourceSampler::stop() {
  if (!impl_->thread.joinable()) fail(ErrorCode::kInternal, "resources: sampler was not started");
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stop_requested = true;
  }
  impl_->wake.notify_all();
  impl_->thread.join();
  std::fclose(impl_->file);
  impl_->file = nullptr;
  ResourceSummary s = impl_->summary;
  const double n = static_cast<double>(std::max<std::size_t>(s.samples, 1));
  s.mean_cpu_percent = impl_->sum_cpu / n;
  s.mean_rss_mb = impl_->sum_rss / n;
  if (impl_->gpu_samples > 0) {
    s.mean_gpu_util_percent = impl_->sum_gpu / static_cast<double>(impl_->gpu_samples);
  } else {
    s.gpu_available = false;
  }
  impl_->nvml.reset();
  return s;
}

}  // namespace hylivo::eval
