// Decode throughput of the io decoders on full-size frames (goal: decoding
// <= 2 % of a 100 ms frame budget), and read throughput of whole bags per
// chunk compression and reader thread count (BM_ReadBag: MB/s of bag and
// messages/s in wall time; its CPU column is the calling thread's, i.e. what
// reading leaves on the estimator's thread). Run: build/<dir>/src/io/bench_io
#include <algorithm>
#include <filesystem>
#include <random>
#include <string>

#include <benchmark/benchmark.h>
#include <bzlib.h>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/io/bag_reader.hpp>
#include <hylivo/io/bag_writer.hpp>
#include <hylivo/io/decoders.hpp>
#include <hylivo/io/ros_serialize.hpp>

#include "../bz2_decoder.hpp"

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

// 4 s as the simulator writes them: 640x480 bgr8 at 10 Hz (textured),
// 32 x 1024 Ouster-style clouds at 10 Hz, IMU at 200 Hz.
std::filesystem::path sequence_bag(Compression c) {
  const auto dir = std::filesystem::temp_directory_path() / "hylivo_bench_io";
  std::filesystem::create_directories(dir);
  const auto path = dir / ("seq_" + std::to_string(static_cast<int>(c)) + ".bag");
  if (std::filesystem::exists(path)) return path;
  BagWriter w(path, c);
  cv::Mat noise(480, 640, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat image;
  cv::GaussianBlur(noise, image, cv::Size(0, 0), 2.0);
  const auto cloud = random_points(32 * 1024, 32);
  CloudLayout layout = ouster_layout();
  layout.height = 32;
  for (int i = 0; i < 800; ++i) {
    const TimeNs t = kStamp + i * 5'000'000LL;
    w.write_imu("/imu", {t, {0.1, 0.2, 0.3}, {0.0, 0.0, 9.81}});
    if (i % 20 == 0) w.write_pointcloud2("/lidar", t, cloud, "lidar", layout);
    if (i % 20 == 10) {
      cv::Mat shifted;
      cv::warpAffine(image, shifted, cv::Mat_<double>({2, 3}, {1, 0, i * 0.5, 0, 1, 0}), image.size(), cv::INTER_NEAREST,
                     cv::BORDER_REFLECT);
      w.write_image("/camera", t, shifted);
    }
  }
  w.close();
  return path;
}

void BM_ReadBag(benchmark::State& state) {
  const auto compression = static_cast<Compression>(state.range(0));
  const auto path = sequence_bag(compression);
  const auto bytes = static_cast<double>(std::filesystem::file_size(path));
  std::size_t messages = 0;
  for (auto _ : state) {
    BagReader reader(path, {}, {static_cast<int>(state.range(1)), std::size_t{128} << 20});
    BagMessage m;
    while (reader.next(m)) {
      benchmark::DoNotOptimize(m.data.data());
      ++messages;
    }
  }
  state.SetLabel(compression == Compression::kBz2 ? "bz2" : compression == Compression::kLz4 ? "lz4" : "none");
  state.counters["bag_MB/s"] = benchmark::Counter(bytes * 1e-6 * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
  state.counters["msgs/s"] = benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadBag)
    ->ArgNames({"compression", "threads"})
    ->ArgsProduct({{static_cast<int>(Compression::kNone), static_cast<int>(Compression::kBz2),
                    static_cast<int>(Compression::kLz4)},
                   {0, 1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// One bz2 chunk as BagWriter writes it (a 640x480 bgr8 textured image, block size 9), decoded by libbz2
/// (decoder 0) or by hylivo's Bz2Decoder (decoder 1): MB/s of decompressed output, one thread.
void BM_Bz2Chunk(benchmark::State& state) {
  cv::Mat noise(480, 640, CV_8UC3);
  cv::RNG rng(5);
  rng.fill(noise, cv::RNG::UNIFORM, 0, 255);
  cv::Mat image;
  cv::GaussianBlur(noise, image, cv::Size(0, 0), 2.0);
  std::vector<char> raw(image.datastart, image.dataend);
  std::vector<char> packed(raw.size() + raw.size() / 50 + 1024);
  auto packed_size = static_cast<unsigned>(packed.size());
  if (BZ2_bzBuffToBuffCompress(packed.data(), &packed_size, raw.data(), static_cast<unsigned>(raw.size()), 9, 0, 30) != BZ_OK) {
    state.SkipWithError("libbz2 cannot compress the test image");
    return;
  }
  packed.resize(packed_size);
  std::vector<std::uint8_t> out(raw.size());
  Bz2Decoder decoder;
  std::string error;
  for (auto _ : state) {
    if (state.range(0) == 0) {
      auto size = static_cast<unsigned>(out.size());
      BZ2_bzBuffToBuffDecompress(reinterpret_cast<char*>(out.data()), &size, packed.data(), packed_size, 0, 0);
    } else {
      decoder.decompress(std::span(reinterpret_cast<const std::uint8_t*>(packed.data()), packed.size()), out, error);
    }
    benchmark::DoNotOptimize(out.data());
  }
  if (!std::equal(out.begin(), out.end(), reinterpret_cast<const std::uint8_t*>(raw.data()))) {
    state.SkipWithError("the decoded chunk differs from the image");
  }
  state.SetLabel(state.range(0) == 0 ? "libbz2" : "hylivo");
  state.counters["out_MB/s"] = benchmark::Counter(static_cast<double>(raw.size()) * 1e-6 * static_cast<double>(state.iterations()),
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Bz2Chunk)->ArgName("decoder")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hylivo::io

BENCHMARK_MAIN();
