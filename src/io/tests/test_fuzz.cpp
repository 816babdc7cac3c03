// Randomized corruption test, built with AddressSanitizer and
// UndefinedBehaviorSanitizer (see CMakeLists.txt): bit flips, truncations and
// random bytes in serialized messages and in whole bags (truncation at every
// record boundary). Every outcome must be a decoded message or hylivo::Error,
// never a crash, an out-of-range read, undefined behaviour or a hang.
#include <random>

#include <gtest/gtest.h>

#include <hylivo/io/bag_reader.hpp>
#include <hylivo/io/decoders.hpp>
#include <hylivo/io/sensor_stream.hpp>

#include "stream_fixture.hpp"
#include "test_util.hpp"

namespace hylivo::io {
namespace {

using Decoder = std::function<void(std::span<const std::uint8_t>)>;

std::vector<std::pair<std::string, std::pair<Bytes, Decoder>>> decoder_cases() {
  const RosHeader h{1, test::kT0, "f"};
  auto pts = test::cloud_at(3);
  std::array<Vlp16Block, 12> blocks{};
  for (auto& b : blocks) b.distance_2mm.fill(1234);
  const std::vector<VelodynePacket> packets{make_vlp16_packet(test::kT0, blocks, 7)};
  const cv::Mat img = test::image_at(5);
  return {
      {"imu", {serialize_imu(h, test::imu_at(3)), [](auto b) { ImuSample s; decode_imu(b, 1.0, s); }}},
      {"ouster", {serialize_pointcloud2(h, pts, ouster_layout()),
                  [](auto b) { LidarScan s; DecodeStats st; decode_pointcloud2(b, {}, s, st); }}},
      {"hesai", {serialize_pointcloud2(h, pts, hesai_layout()),
                 [](auto b) { LidarScan s; DecodeStats st; decode_pointcloud2(b, {}, s, st); }}},
      {"livox", {serialize_livox_custom(h, pts), [](auto b) { LidarScan s; DecodeStats st; decode_livox_custom(b, s, st); }}},
      {"velodyne", {serialize_velodyne_scan(h, packets),
                    [](auto b) { LidarScan s; DecodeStats st; decode_velodyne_scan(b, s, st); }}},
      {"image", {serialize_image(h, img), [](auto b) { ImageFrame f; decode_image(b, f); }}},
      {"rgb", {serialize_image(h, cv::Mat(4, 5, CV_8UC3, cv::Scalar(1, 2, 3)), "rgb8"),
               [](auto b) { ImageFrame f; decode_image(b, f); }}},
      {"jpeg", {serialize_compressed_image(h, img, "jpeg"), [](auto b) { ImageFrame f; decode_compressed_image(b, f); }}},
      {"png", {serialize_compressed_image(h, img, "png"), [](auto b) { ImageFrame f; decode_compressed_image(b, f); }}},
      {"navsat", {serialize_navsatfix(h, {2, 1, 22.5, 113.9, 10.0}), [](auto b) { NavSatFix f; decode_navsatfix(b, f); }}},
  };
}

/// Runs `f`; only hylivo::Error may escape.
template <class F>
void survives(const F& f, const std::string& what) {
  try {
    f();
  } catch (const Error&) {
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": non-hylivo exception " << e.what();
  }
}

void mutate(Bytes& b, std::mt19937& rng) {
  if (b.empty()) return;
  std::uniform_int_distribution<std::size_t> pos(0, b.size() - 1);
  switch (rng() % 3) {
    case 0:  // bit flips
      for (int k = 0, n = 1 + static_cast<int>(rng() % 8); k < n; ++k) b[pos(rng)] ^= static_cast<std::uint8_t>(1U << (rng() % 8));
      break;
    case 1:  // truncation
      b.resize(pos(rng));
      break;
    default: {  // a window of random bytes
      const std::size_t at = pos(rng);
      const std::size_t n = std::min<std::size_t>(b.size() - at, 1 + rng() % 16);
      for (std::size_t k = 0; k < n; ++k) b[at + k] = static_cast<std::uint8_t>(rng());
    }
  }
}

TEST(Fuzz, DecodersSurviveCorruptedMessages) {
  std::mt19937 rng(12345);
  for (const auto& [name, c] : decoder_cases()) {
    const auto& [valid, decode] = c;
    survives([&] { decode(valid); }, name + " valid");
    for (std::size_t len = 0; len < std::min<std::size_t>(valid.size(), 200); ++len) {
      survives([&] { decode(std::span(valid).first(len)); }, name + " prefix");
    }
    for (int i = 0; i < 400; ++i) {
      Bytes b = valid;
      mutate(b, rng);
      survives([&] { decode(b); }, name + " mutated");
    }
    Bytes random(valid.size());
    for (auto& x : random) x = static_cast<std::uint8_t>(rng());
    survives([&] { decode(random); }, name + " random");
  }
}

/// Offsets of the top-level records of a bag (record boundaries).
std::vector<std::uint64_t> record_boundaries(const Bytes& bag) {
  std::vector<std::uint64_t> out;
  std::uint64_t pos = 13;
  while (pos + 4 <= bag.size()) {
    out.push_back(pos);
    std::uint32_t hlen = 0, dlen = 0;
    std::memcpy(&hlen, bag.data() + pos, 4);
    if (pos + 8 + hlen > bag.size()) break;
    std::memcpy(&dlen, bag.data() + pos + 4 + hlen, 4);
    pos += 8 + hlen + dlen;
  }
  return out;
}

Bytes read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_file(const std::filesystem::path& p, const Bytes& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

void read_everything(const std::filesystem::path& bag, const std::string& what) {
  survives([&] {
    SensorStream s({bag}, test::recording_sensors());
    SensorMessage m;
    int guard = 0;
    while (s.next(m) && ++guard < 100000) {
    }
    EXPECT_LT(guard, 100000) << what << ": stream does not end";
  }, what);
  survives([&] {
    BagReader r(bag);
    BagMessage m;
    while (r.next(m)) {
    }
  }, what + " (reader)");
}

TEST(Fuzz, BagReaderSurvivesTruncationAndCorruption) {
  const auto dir = test::temp_dir("fuzz");
  std::mt19937 rng(777);
  for (const Compression c : {Compression::kNone, Compression::kBz2, Compression::kLz4}) {
    const auto good = dir / "good.bag";
    test::write_recording(good, c, {0.3, 0});
    const Bytes valid = read_file(good);
    const auto bad = dir / "bad.bag";
    const auto bounds = record_boundaries(valid);
    ASSERT_GT(bounds.size(), 5U);
    for (const std::uint64_t cut : bounds) {  // truncation at every record boundary (and just after it)
      for (const std::uint64_t at : {cut, cut + 5}) {
        write_file(bad, Bytes(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(std::min<std::uint64_t>(at, valid.size()))));
        read_everything(bad, "truncated at " + std::to_string(at));
      }
    }
    for (int i = 0; i < 60; ++i) {
      Bytes b = valid;
      mutate(b, rng);
      write_file(bad, b);
      read_everything(bad, "mutation " + std::to_string(i));
    }
  }
}

}  // namespace
}  // namespace hylivo::io
