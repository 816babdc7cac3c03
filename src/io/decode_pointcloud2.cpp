// sensor_msgs/PointCloud2 -> LidarScan, by field name and datatype.
#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <vector>

#include <hylivo/io/decoders.hpp>

#include "byte_reader.hpp"
#include "point_time.hpp"

namespace hylivo::io {

using detail::ByteReader;

namespace {

struct Field {
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
};

constexpr std::size_t kNoField = std::numeric_limits<std::size_t>::max();

std::size_t datatype_size(std::uint8_t t) {
  static constexpr std::size_t sizes[] = {0, 1, 1, 2, 2, 4, 4, 4, 8};
  return t <= 8 ? sizes[t] : 0;
}

template <class T>
T load(const std::uint8_t* p, bool swap) {
  std::array<std::uint8_t, sizeof(T)> b;
  std::memcpy(b.data(), p, sizeof(T));
  if (swap) std::reverse(b.begin(), b.end());
  T v;
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

double load_value(const std::uint8_t* p, std::uint8_t datatype, bool swap) {
  switch (datatype) {
    case 1: return load<std::int8_t>(p, swap);
    case 2: return load<std::uint8_t>(p, swap);
    case 3: return load<std::int16_t>(p, swap);
    case 4: return load<std::uint16_t>(p, swap);
    case 5: return load<std::int32_t>(p, swap);
    case 6: return load<std::uint32_t>(p, swap);
    case 7: return load<float>(p, swap);
    case 8: return load<double>(p, swap);
    default: return 0.0;
  }
}

struct Layout {
  std::vector<Field> fields;
  std::size_t x = kNoField, y = kNoField, z = kNoField, intensity = kNoField, time = kNoField, ring = kNoField;
};

std::size_t find_field(const Layout& l, std::initializer_list<const char*> names) {
  for (const char* n : names) {
    for (std::size_t i = 0; i < l.fields.size(); ++i) {
      if (l.fields[i].name == n && datatype_size(l.fields[i].datatype) > 0) return i;
    }
  }
  return kNoField;
}

std::string field_list(const Layout& l) {
  std::string s;
  for (const auto& f : l.fields) s += (s.empty() ? "" : ", ") + f.name;
  return s.empty() ? "none" : s;
}

void resolve(Layout& l, const LidarCalibration& calib) {
  l.x = find_field(l, {"x"});
  l.y = find_field(l, {"y"});
  l.z = find_field(l, {"z"});
  for (const std::size_t i : {l.x, l.y, l.z}) {
    if (i == kNoField || (l.fields[i].datatype != 7 && l.fields[i].datatype != 8)) {
      fail(ErrorCode::kMissingField, "PointCloud2 needs float32/float64 fields x, y, z; it has: {}", field_list(l));
    }
  }
  l.intensity = find_field(l, {"intensity", "reflectivity"});
  l.ring = find_field(l, {"ring", "line"});
  if (calib.time_field == "auto") {
    l.time = find_field(l, {"t", "time", "timestamp", "offset_time"});
  } else {
    l.time = find_field(l, {calib.time_field.c_str()});
    if (l.time == kNoField) {
      fail(ErrorCode::kMissingField, "PointCloud2 has no per-point time field '{}' (sensors.lidar.time_field); it has: "
           "{}", calib.time_field, field_list(l));
    }
  }
}

Layout read_fields(ByteReader& r) {
  Layout l;
  const auto n = r.get_array_length(13);
  l.fields.resize(n);
  for (auto& f : l.fields) {
    f.name = r.get_string();
    f.offset = r.get<std::uint32_t>();
    f.datatype = r.get<std::uint8_t>();
    (void)r.get<std::uint32_t>();  // count
  }
  return l;
}

}  // namespace

void decode_pointcloud2(std::span<const std::uint8_t> bytes, const LidarCalibration& calib, LidarScan& out,
                        DecodeStats& stats) {
  ByteReader r(bytes, "sensor_msgs/PointCloud2");
  out.stamp = r.get_header_stamp();
  const auto height = r.get<std::uint32_t>();
  const auto width = r.get<std::uint32_t>();
  Layout l = read_fields(r);
  const bool swap = (r.get<std::uint8_t>() != 0) != (std::endian::native == std::endian::big);
  const auto point_step = r.get<std::uint32_t>();
  const auto row_step = r.get<std::uint32_t>();
  const auto size = r.get_array_length(1);
  const std::uint8_t* data = r.take(size);
  resolve(l, calib);
  for (const auto& f : l.fields) {
    if (datatype_size(f.datatype) > 0 && static_cast<std::uint64_t>(f.offset) + datatype_size(f.datatype) > point_step) {
      fail(ErrorCode::kBadData, "PointCloud2 field '{}' (offset {}) does not fit in point_step {}; the message is damaged",
           f.name, f.offset, point_step);
    }
  }
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(width) * point_step;
  if (height > 0 && width > 0 &&
      (row_step < row_bytes || static_cast<std::uint64_t>(row_step) * (height - 1) + row_bytes > size)) {
    fail(ErrorCode::kBadData, "PointCloud2 {}x{} points (point_step {}, row_step {}) do not fit in {} data bytes; the "
         "message is damaged", width, height, point_step, row_step, size);
  }
  const detail::PointTimeDecoder time_decoder(calib, l.time == kNoField ? 0 : l.fields[l.time].datatype);
  out.points.clear();
  out.points.reserve(static_cast<std::size_t>(width) * height);
  const auto value = [&](const std::uint8_t* p, std::size_t f) {
    return load_value(p + l.fields[f].offset, l.fields[f].datatype, swap);
  };
  for (std::uint32_t row = 0; row < height; ++row) {
    for (std::uint32_t col = 0; col < width; ++col) {
      const std::uint8_t* p = data + static_cast<std::size_t>(row) * row_step + static_cast<std::size_t>(col) * point_step;
      LidarPoint pt;
      pt.x = static_cast<float>(value(p, l.x));
      pt.y = static_cast<float>(value(p, l.y));
      pt.z = static_cast<float>(value(p, l.z));
      if (!std::isfinite(pt.x) || !std::isfinite(pt.y) || !std::isfinite(pt.z)) {
        ++stats.nonfinite;
        continue;
      }
      if (pt.x == 0.F && pt.y == 0.F && pt.z == 0.F) {
        ++stats.no_return;
        continue;
      }
      pt.intensity = l.intensity == kNoField ? 0.F : static_cast<float>(value(p, l.intensity));
      pt.ring = l.ring == kNoField ? 0 : static_cast<std::uint16_t>(value(p, l.ring));
      pt.offset_ns = l.time == kNoField ? 0 : time_decoder.offset_ns(value(p, l.time), out.stamp);
      out.points.push_back(pt);
    }
  }
  detail::rebase_to_earliest(out);
}

}  // namespace hylivo::io
