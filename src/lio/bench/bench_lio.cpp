// LIO time per frame on a synthetic indoor hall (box world) scanned by a
// spinning 32/64/128-beam, 1024-column LiDAR at 10 Hz with a 200 Hz IMU.
// Reports the median / 90th percentile of the LIO time per frame (propagation,
// undistortion, downsampling, update, map update), the threads used and the
// peak resident memory. Run:
//   build/<dir>/src/lio/bench_lio --benchmark_counters_tabular=true
// Environment: HYLIVO_BENCH_SECONDS (default 20), HYLIVO_BENCH_THREADS (2).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <hylivo/common/timer.hpp>
#include <hylivo/lio/testing/lio_driver.hpp>

namespace {

using hylivo::lio::testing::Box;

double env_or(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::atof(v) : fallback;
}

double peak_rss_mb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::atof(line.c_str() + 6) / 1024.0;
  }
  return 0.0;
}

hylivo::lio::testing::WorldOptions hall(int beams) {
  hylivo::lio::testing::WorldOptions wo;
  wo.room = {{-20.0, -12.0, -1.5}, {22.0, 14.0, 7.0}};
  wo.obstacles.clear();
  for (int i = -3; i <= 3; ++i) {  // two rows of pillars
    wo.obstacles.push_back({{6.0 * i - 0.4, -6.4, -1.5}, {6.0 * i + 0.4, -5.6, 7.0}});
    wo.obstacles.push_back({{6.0 * i - 0.4, 5.6, -1.5}, {6.0 * i + 0.4, 6.4, 7.0}});
  }
  wo.obstacles.push_back({{-9.0, 1.5, -1.5}, {-6.0, 3.0, 0.0}});  // crates
  wo.obstacles.push_back({{8.0, -3.0, -1.5}, {10.0, -1.0, 1.0}});
  wo.beams = beams;
  wo.columns = 1024;
  wo.fov_up_deg = 22.5;
  wo.fov_down_deg = -22.5;
  wo.range_noise_m = 0.01;
  wo.gyro_noise = 2e-3;
  wo.accel_noise = 2e-2;
  wo.amplitude_m = 3.0;
  return wo;
}

void BM_LioHall(benchmark::State& state) {
  const int beams = static_cast<int>(state.range(0));
  const double seconds = env_or("HYLIVO_BENCH_SECONDS", 20.0);
  const int threads = static_cast<int>(env_or("HYLIVO_BENCH_THREADS", 2.0));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::vector<double> frame_ms;
  for (auto _ : state) {
    hylivo::lio::testing::SyntheticWorld world(hall(beams));
    hylivo::SensorConfig sensors;
    sensors.lidar.T_imu_lidar.topRightCorner<3, 1>() = world.options().T_imu_lidar.t;
    sensors.imu.gyro_noise = 2e-3;
    sensors.imu.accel_noise = 2e-2;
    hylivo::lio::LioEstimator lio(hylivo::lio::LioConfig{}, sensors);
    frame_ms.clear();
    hylivo::lio::testing::drive_lio(world, seconds, lio,
                                    [&](const hylivo::lio::LioEstimator&, const hylivo::FrameStats& s) {
                                      frame_ms.push_back(s.get(hylivo::Column::kLioTotalMs));
                                    });
    double total = 0.0;
    for (double ms : frame_ms) total += ms;
    state.SetIterationTime(total * 1e-3);
  }
  std::vector<double> sorted = frame_ms;
  std::sort(sorted.begin(), sorted.end());
  const auto at = [&](double q) { return sorted.empty() ? 0.0 : sorted[static_cast<std::size_t>(q * (sorted.size() - 1))]; };
  state.counters["frames"] = static_cast<double>(sorted.size());
  state.counters["median_ms"] = at(0.5);
  state.counters["p90_ms"] = at(0.9);
  state.counters["max_ms"] = at(1.0);
  state.counters["threads"] = threads;
  state.counters["peak_rss_mb"] = peak_rss_mb();
}

}  // namespace

BENCHMARK(BM_LioHall)->Arg(32)->Arg(64)->Arg(128)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
