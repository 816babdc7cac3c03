// LIO-only vs LIO + sparse-direct end to end on the LIO test world with
// rendered 640x480 images (tests/lio_sd_run.hpp): position RMSE against ground
// truth, per-axis RMSE, real-time factor, exposure tracking. Long: not a test.
//   bench_vio_e2e --benchmark_filter=Room      the box room with obstacles ("steady")
//   bench_vio_e2e --benchmark_filter=Corridor  LiDAR-degenerate along x, well lit
//   bench_vio_e2e --benchmark_filter=Lights    the corridor with local lights switching
//                                              (half the faces ×0.5 / ×1.6): SD's baseline
//                                              under illumination change for the hybrid module
#include <benchmark/benchmark.h>

#include "../tests/lio_sd_run.hpp"

namespace {

using hylivo::vio::testing::LioSdRun;
using hylivo::vio::testing::RunOptions;
using hylivo::vio::testing::RunResult;

void report(benchmark::State& bm, const RunResult& r) {
  bm.counters["rmse_m"] = r.rmse_m;
  bm.counters["max_m"] = r.max_m;
  bm.counters["rmse_x_m"] = r.rmse_axis.x();
  bm.counters["rmse_y_m"] = r.rmse_axis.y();
  bm.counters["rmse_z_m"] = r.rmse_axis.z();
  bm.counters["realtime_factor"] = r.realtime_factor;
  bm.counters["median_vio_ms"] = r.median_vio_ms;
  bm.counters["exposure_r"] = r.exposure_correlation;
  bm.counters["exposure_max_rel_err"] = r.exposure_max_rel_error;
  bm.counters["patches"] = r.mean_patches;
  bm.counters["rejected"] = r.mean_rejected;
}

RunOptions options(bool corridor, bool with_sd) {
  RunOptions o;
  if (corridor) {
    o.world = hylivo::vio::testing::corridor_world();
    o.lio.max_range_m = 12.0;
  }
  o.world.gyro_noise = 2e-3;
  o.world.accel_noise = 3e-2;
  o.lio.exposure_noise = 0.1;
  o.with_sd = with_sd;
  o.duration_s = 20.0;
  o.gain = [](double t) { return 1.0 + 0.25 * std::sin(0.4 * t); };
  return o;
}

void BM_Room(benchmark::State& bm) {
  for (auto _ : bm) report(bm, LioSdRun(options(false, bm.range(0) != 0)).run());
}
void BM_Corridor(benchmark::State& bm) {
  for (auto _ : bm) report(bm, LioSdRun(options(true, bm.range(0) != 0)).run());
}
void BM_Lights(benchmark::State& bm) {
  RunOptions o = options(true, bm.range(0) != 0);
  o.face_light = [](double t, int face) {
    const int phase = static_cast<int>(t / 4.0) % 3;  // every 4 s: off, dim, bright on odd faces
    if (face % 2 == 0 || phase == 0) return 1.0;
    return phase == 1 ? 0.5 : 1.6;
  };
  for (auto _ : bm) report(bm, LioSdRun(o).run());
}
BENCHMARK(BM_Room)->ArgName("sd")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Corridor)->ArgName("sd")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Lights)->ArgName("sd")->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
