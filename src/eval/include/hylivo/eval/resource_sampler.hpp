#pragma once
// Background sampler of the process's resource use (≈10 Hz, cheap):
//   CPU %      from /proc/self/stat (utime+stime; 100 % = one core)
//   RSS (MB)   from /proc/self/status (VmRSS)
//   GPU util % and GPU memory (MB) through NVML, loaded at run time with
//   dlopen("libnvidia-ml.so.1"); without an NVIDIA driver the GPU cells stay
//   empty and gpu_available is false (never an error).
// Each sample is one line of resources.csv: t_s,cpu_percent,rss_mb,gpu_util_percent,gpu_mem_mb
//
//   ResourceSampler sampler(run_dir / "resources.csv");
//   sampler.start();  ...work...  ResourceSummary s = sampler.stop();
#include <atomic>
#include <filesystem>
#include <memory>
#include <thread>

namespace hylivo::eval {

struct ResourceSummary {
  std::size_t samples = 0;
  double peak_rss_mb = 0.0;
  double mean_rss_mb = 0.0;
  double mean_cpu_percent = 0.0;
  double peak_cpu_percent = 0.0;
  bool gpu_available = false;
  double peak_gpu_mem_mb = 0.0;
  double mean_gpu_util_percent = 0.0;
};

/// One reading; GPU fields are NaN when unavailable.
struct ResourceSample {
  double t_s = 0.0;
  double cpu_percent = 0.0;
  double rss_mb = 0.0;
  double gpu_util_percent = 0.0;
  double gpu_mem_mb = 0.0;
};

class ResourceSampler {
 public:
  /// The CSV is created by start() (throws hylivo::Error(kIo) when it cannot be written).
  explicit ResourceSampler(std::filesystem::path csv_path, double rate_hz = 10.0);
  ~ResourceSampler();  ///< stops the thread if still running
  ResourceSampler(const ResourceSampler&) = delete;
  ResourceSampler& operator=(const ResourceSampler&) = delete;

  void start();
  /// Takes a last sample, joins the thread, closes the CSV and returns the summary.
  ResourceSummary stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Current process CPU time (user + system) in seconds, from /proc/self/stat.
double process_cpu_seconds();
/// Current resident set size in MB (VmRSS of /proc/self/status).
double process_rss_mb();

}  // namespace hylivo::eval
