// Decode throughput of the io decoders on full-size frames (goal: decoding
// <= 2 % of a 100 ms frame budget). Run: build/<dir>/src/io/bench_io
#include <random>

#include <benchmark/benchmark.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/io/decoders.hpp>
#include <hylivo/io/ros_serialize.hpp>

namespace hylivo::io {
namespace {

constexpr TimeNs kStamp = 1'700'000'000LL * kNsPerSec;

std::vector<LidarPoint> random_points(std::size_t n, int rings) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-50.F, 50.F);
  std::vector<LidarPoint> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i] = {u(rng), u(rng), u(rng) * 0.1F, static_cast<float>(i % 255),
              static_cast<std::int32_t>(i * 100'000'000 / n), static_cast<std::uint16_t>(i % static_cast<std::size_t>(rings))};
  }
  return pts;
}

void set_budget(benchmark::State& state) {
  state.counters["budget_%"] = benchmark::Counter(
      static_cast<double>(state.iterations()) / 1000.0,  // inverted rate = 1000 * t / n = % of 100 ms per decode
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_Ouster128x1024(benchmark::State& state) {
  CloudLayout layout = ouster_layout();
  layout.height = 128;
  const Bytes msg = serialize_pointcloud2({0, kStamp, "os"}, random_points(128 * 1024, 128), layout);
  LidarScan scan;
  DecodeStats stats;
  const LidarCalibration calib;
  for (auto _ : state) {
    decode_pointcloud2(msg, calib, scan, stats);
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.SetItemsProcessed(state.iterations() * 128 * 1024);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(msg.size()));
  set_budget(state);
}
BENCHMARK(BM_Ouster128x1024)->Unit(benchmark::kMillisecond);

void BM_LivoxCustom24000(benchmark::State& state) {
  const Bytes msg = serialize_livox_custom({0, kStamp, "livox"}, random_points(24000, 6));
  LidarScan scan;
  DecodeStats stats;
  for (auto _ : state) {
    decode_livox_custom(msg, scan, stats);
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.SetItemsProcessed(state.iterations() * 24000);
  set_budget(state);
}
BENCHMARK(BM_LivoxCustom24000)->Unit(benchmark::kMillisecond);

void BM_Vlp16Scan(benchmark::State& state) {
  std::vector<VelodynePacket> packets;
  std::array<Vlp16Block, 12> blocks{};
  for (int p = 0; p < 76; ++p) {  // one 10 Hz revolution
    for (int b = 0; b < 12; ++b) {
      auto& blk = blocks[static_cast<std::size_t>(b)];
      blk.azimuth_centideg = static_cast<std::uint16_t>((p * 12 + b) * 40 % 36000);
      blk.distance_2mm.fill(static_cast<std::uint16_t>(2000 + b * 10));
    }
    packets.push_back(make_vlp16_packet(kStamp + p * 1'327'000, blocks, 0));
  }
  const Bytes msg = serialize_velodyne_scan({0, kStamp, "velodyne"}, packets);
  LidarScan scan;
  DecodeStats stats;
  for (auto _ : state) {
    decode_velodyne_scan(msg, scan, stats);
    benchmark::DoNotOptimize(scan.points.data());
  }
  state.SetItemsProcessed(state.iterations() * 76 * 384);
  set_budget(state);
}
BENCHMARK(BM_Vlp16Scan)->Unit(benchmark::kMillisecond);

cv::Mat test_image() {
  cv::Mat m(540, 720, CV_8UC1);
  cv::RNG rng(3);
  rng.fill(m, cv::RNG::UNIFORM, 0, 255);
  cv::Mat smooth;
  cv::blur(m, smooth, cv::Size(9, 9));  // image-like content for the JPEG
  return smooth;
}

void BM_Image720x540Mono(benchmark::State& state) {
  const Bytes msg = serialize_image({0, kStamp, "cam"}, test_image());
  for (auto _ : state) {
    ImageFrame f;  // as SensorStream does: a fresh image per frame
    decode_image(msg, f);
    benchmark::DoNotOptimize(f.image.data);
  }
  set_budget(state);
}
BENCHMARK(BM_Image720x540Mono)->Unit(benchmark::kMillisecond);

void BM_Jpeg720x540Mono(benchmark::State& state) {
  const Bytes msg = serialize_compressed_image({0, kStamp, "cam"}, test_image(), "jpeg", 90);
  for (auto _ : state) {
    ImageFrame f;
    decode_compressed_image(msg, f);
    benchmark::DoNotOptimize(f.image.data);
  }
  set_budget(state);
}
BENCHMARK(BM_Jpeg720x540Mono)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hylivo::io

BENCHMARK_MAIN();
