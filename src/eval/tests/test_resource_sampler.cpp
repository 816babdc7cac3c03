#include <gtest/gtest.h>

#include <dlfcn.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <hylivo/eval/resource_sampler.hpp>

namespace hylivo::eval {
namespace {

std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

TEST(ResourceSampler, ProcReadersSeeThisProcess) {
  EXPECT_GT(process_rss_mb(), 1.0);
  const double before = process_cpu_seconds();
  volatile double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(200)) sink = sink + 1.0;
  EXPECT_GT(process_cpu_seconds(), before);
}

TEST(ResourceSampler, WritesCsvAndSeesCpuAndMemory) {
  const auto path = std::filesystem::temp_directory_path() / "hylivo_test_resources.csv";
  ResourceSampler sampler(path, 20.0);
  sampler.start();
  const double rss0 = process_rss_mb();
  std::vector<char> block(200U << 20U, 1);  // 200 MB, touched
  volatile double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(600)) sink = sink + block[1000];
  const ResourceSummary s = sampler.stop();
  const auto lines = lines_of(path);
  ASSERT_GE(lines.size(), 4U);
  EXPECT_EQ(lines[0], "t_s,cpu_percent,rss_mb,gpu_util_percent,gpu_mem_mb");
  EXPECT_EQ(lines.size(), s.samples + 1);
  EXPECT_GT(s.peak_rss_mb, rss0 + 150.0);
  EXPECT_GT(s.peak_cpu_percent, 20.0);  // a busy loop, even on a shared machine
  EXPECT_LE(s.mean_cpu_percent, s.peak_cpu_percent);
  void* nvml = dlopen("libnvidia-ml.so.1", RTLD_NOW | RTLD_LOCAL);
  if (nvml == nullptr) {
    EXPECT_FALSE(s.gpu_available);
    EXPECT_TRUE(lines[1].ends_with(",,"));
  } else {
    dlclose(nvml);
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace hylivo::eval
