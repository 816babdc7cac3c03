// Throughput of the simulator: Embree rays per second for LiDAR scans and
// rendered images, and the time per image / scan (not part of ctest).
#include <benchmark/benchmark.h>

#include <hylivo/sim/simulator.hpp>
#include <hylivo/sim/world.hpp>

namespace hylivo::sim {
namespace {

SimConfig config_for(const std::string& scenario) {
  ScenarioOptions o;
  o.scenario = scenario;
  return resolve_config(o);
}

void BM_LidarScan(benchmark::State& state, const std::string& scenario) {
  const World world(config_for(scenario));
  const Trajectory& tr = world.trajectory();
  int j = 40;
  const std::uint64_t before = world.caster().rays_cast();
  for (auto _ : state) {
    const double t = j / world.config().lidar.rate_hz;
    benchmark::DoNotOptimize(world.lidar().scan(j++, t, to_stamp(t), [&](double s) { return tr.pose(s); }));
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(world.caster().rays_cast() - before),
                                                benchmark::Counter::kIsRate);
}

void BM_RenderImage(benchmark::State& state, const std::string& scenario) {
  World world(config_for(scenario));
  int i = 80;
  const ExposureState ex{world.config().camera.exposure_s, world.config().camera.gain};
  const std::uint64_t before = world.caster().rays_cast();
  for (auto _ : state) {
    benchmark::DoNotOptimize(world.camera().render(i, i * 0.05, ex, world.trajectory()));
    ++i;
  }
  state.counters["rays/s"] = benchmark::Counter(static_cast<double>(world.caster().rays_cast() - before),
                                                benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(BM_LidarScan, steady, std::string("steady"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LidarScan, cave, std::string("cave"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_LidarScan, valley, std::string("valley"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderImage, steady, std::string("steady"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderImage, cave, std::string("cave"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_RenderImage, quad, std::string("quad"))->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hylivo::sim

BENCHMARK_MAIN();
