// Livox CustomMsg and Velodyne VLP-16 packets -> LidarScan.
#include <array>
#include <cmath>
#include <numbers>

#include <hylivo/io/decoders.hpp>

#include "byte_reader.hpp"
#include "point_time.hpp"

namespace hylivo::io {

using detail::ByteReader;

void decode_livox_custom(std::span<const std::uint8_t> bytes, LidarScan& out, DecodeStats& stats) {
  ByteReader r(bytes, "livox CustomMsg");
  out.stamp = r.get_header_stamp();
  (void)r.get<std::uint64_t>();  // timebase (sensor clock); offsets are relative to it and to the header stamp
  (void)r.get<std::uint32_t>();  // point_num (the array length is authoritative)
  (void)r.get<std::uint8_t>();   // lidar_id
  r.skip(3);
  constexpr std::size_t kPointSize = 19;
  const auto n = r.get_array_length(kPointSize);
  const std::uint8_t* data = r.take(static_cast<std::size_t>(n) * kPointSize);
  out.points.clear();
  out.points.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    const std::uint8_t* p = data + static_cast<std::size_t>(i) * kPointSize;
    std::uint32_t offset = 0;
    std::array<float, 3> xyz{};
    std::memcpy(&offset, p, 4);
    std::memcpy(xyz.data(), p + 4, 12);
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) {
      ++stats.nonfinite;
      continue;
    }
    if (xyz[0] == 0.F && xyz[1] == 0.F && xyz[2] == 0.F) {
      ++stats.no_return;
      continue;
    }
    LidarPoint pt;
    pt.x = xyz[0];
    pt.y = xyz[1];
    pt.z = xyz[2];
    pt.intensity = p[16];
    pt.offset_ns = static_cast<std::int32_t>(std::min<std::uint32_t>(offset, 2'000'000'000U));
    pt.ring = p[18];
    out.points.push_back(pt);
  }
}

namespace {

constexpr std::size_t kPacketSize = 1206;
constexpr int kBlocks = 12;
constexpr int kLasers = 16;
constexpr double kFiringCycleUs = 55.296;  // one firing sequence of the 16 lasers
constexpr double kLaserStepUs = 2.304;     // between consecutive lasers
/// VLP-16 vertical angle of laser id 0..15 (degrees), interleaved.
constexpr std::array<int, kLasers> kVerticalDeg = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};

struct Trig {
  std::array<double, kLasers> cos_v{}, sin_v{};
  Trig() {
    for (int i = 0; i < kLasers; ++i) {
      const double a = kVerticalDeg[static_cast<std::size_t>(i)] * std::numbers::pi / 180.0;
      cos_v[static_cast<std::size_t>(i)] = std::cos(a);
      sin_v[static_cast<std::size_t>(i)] = std::sin(a);
    }
  }
};
const Trig& trig() {
  static const Trig t;
  return t;
}

std::uint16_t u16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }

/// Azimuth step (0.01 deg) from block b to the next valid block, for the interpolation of the second sequence.
int azimuth_gap(const std::uint8_t* packet, int b) {
  const int cur = u16(packet + b * 100 + 2);
  const int nb = b + 1 < kBlocks ? b + 1 : b - 1;
  const int other = u16(packet + nb * 100 + 2);
  int gap = b + 1 < kBlocks ? other - cur : cur - other;
  if (gap < 0) gap += 36000;
  return gap > 100 ? 0 : gap;  // implausible jump (damaged or first block): no interpolation
}

void decode_packet(const std::uint8_t* packet, TimeNs packet_offset_ns, LidarScan& out, DecodeStats& stats) {
  const Trig& t = trig();
  for (int b = 0; b < kBlocks; ++b) {
    const std::uint8_t* block = packet + b * 100;
    if (block[0] != 0xFF || block[1] != 0xEE) continue;  // not an upper-bank data block
    const int azimuth = u16(block + 2);
    const int gap = azimuth_gap(packet, b);
    for (int seq = 0; seq < 2; ++seq) {
      for (int laser = 0; laser < kLasers; ++laser) {
        const std::uint8_t* ret = block + 4 + (seq * kLasers + laser) * 3;
        const int raw = u16(ret);
        if (raw == 0) {
          ++stats.no_return;
          continue;
        }
        const double t_us = (2 * b + seq) * kFiringCycleUs + laser * kLaserStepUs;
        const double fraction = (seq * kFiringCycleUs + laser * kLaserStepUs) / (2.0 * kFiringCycleUs);
        const double az_deg = std::fmod(azimuth + gap * fraction, 36000.0) * 0.01;
        const double az = az_deg * std::numbers::pi / 180.0;
        const double d = raw * 0.002;
        const auto li = static_cast<std::size_t>(laser);
        LidarPoint p;
        p.x = static_cast<float>(d * t.cos_v[li] * std::cos(az));
        p.y = static_cast<float>(-d * t.cos_v[li] * std::sin(az));
        p.z = static_cast<float>(d * t.sin_v[li]);
        p.intensity = ret[2];
        p.ring = static_cast<std::uint16_t>((kVerticalDeg[li] + 15) / 2);
        p.offset_ns = static_cast<std::int32_t>(packet_offset_ns + std::llround(t_us * 1000.0));
        out.points.push_back(p);
      }
    }
  }
}

}  // namespace

void decode_velodyne_scan(std::span<const std::uint8_t> bytes, LidarScan& out, DecodeStats& stats) {
  ByteReader r(bytes, "velodyne_msgs/VelodyneScan");
  out.stamp = r.get_header_stamp();
  const auto n = r.get_array_length(8 + kPacketSize);
  out.points.clear();
  out.points.reserve(static_cast<std::size_t>(n) * kBlocks * 2 * kLasers);
  for (std::uint32_t i = 0; i < n; ++i) {
    const TimeNs packet_stamp = r.get_time();
    const std::uint8_t* packet = r.take(kPacketSize);
    const TimeNs offset = packet_stamp - out.stamp;
    if (offset < -2 * kNsPerSec || offset > 2 * kNsPerSec) {
      fail(ErrorCode::kBadData, "VelodyneScan at {:.9f} s holds a packet {:.3f} s away from the scan stamp; the packet "
           "stamps are inconsistent (damaged message?)", to_seconds(out.stamp), to_seconds(offset));
    }
    decode_packet(packet, offset, out, stats);
  }
  detail::rebase_to_earliest(out);
}

}  // namespace hylivo::io
