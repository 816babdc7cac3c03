#include <hylivo/io/ros_serialize.hpp>

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include <hylivo/common/error.hpp>

#include "byte_writer.hpp"

namespace hylivo::io {
namespace {

using detail::ByteWriter;

std::size_t datatype_size(PointDatatype t) {
  switch (t) {
    case PointDatatype::kInt8:
    case PointDatatype::kUint8: return 1;
    case PointDatatype::kInt16:
    case PointDatatype::kUint16: return 2;
    case PointDatatype::kInt32:
    case PointDatatype::kUint32:
    case PointDatatype::kFloat32: return 4;
    case PointDatatype::kFloat64: return 8;
  }
  return 0;
}

template <class T>
void store(std::uint8_t* dst, double v) {
  T value{};
  if constexpr (std::is_integral_v<T>) {
    value = static_cast<T>(std::llround(v));
  } else {
    value = static_cast<T>(v);
  }
  std::memcpy(dst, &value, sizeof(T));
}

void store_value(std::uint8_t* dst, PointDatatype t, double v) {
  switch (t) {
    case PointDatatype::kInt8: store<std::int8_t>(dst, v); break;
    case PointDatatype::kUint8: store<std::uint8_t>(dst, v); break;
    case PointDatatype::kInt16: store<std::int16_t>(dst, v); break;
    case PointDatatype::kUint16: store<std::uint16_t>(dst, v); break;
    case PointDatatype::kInt32: store<std::int32_t>(dst, v); break;
    case PointDatatype::kUint32: store<std::uint32_t>(dst, v); break;
    case PointDatatype::kFloat32: store<float>(dst, v); break;
    case PointDatatype::kFloat64: store<double>(dst, v); break;
  }
}

double attribute_value(const LidarPoint& p, PointAttribute a, TimeNs stamp, const CloudLayout& layout) {
  switch (a) {
    case PointAttribute::kX: return p.x;
    case PointAttribute::kY: return p.y;
    case PointAttribute::kZ: return p.z;
    case PointAttribute::kIntensity: return p.intensity;
    case PointAttribute::kRing: return p.ring;
    case PointAttribute::kTime: {
      if (!layout.absolute_time) return static_cast<double>(p.offset_ns) * layout.time_per_ns;
      // absolute: seconds and ns parts separately to keep double precision
      const double base = static_cast<double>(stamp / kNsPerSec) * (layout.time_per_ns * 1e9);
      return base + static_cast<double>(stamp % kNsPerSec + p.offset_ns) * layout.time_per_ns;
    }
    case PointAttribute::kPadding: return 0.0;
  }
  return 0.0;
}

std::string encoding_for(const cv::Mat& image) {
  switch (image.type()) {
    case CV_8UC1: return "mono8";
    case CV_8UC3: return "bgr8";
    case CV_8UC4: return "bgra8";
    case CV_16UC1: return "mono16";
    default: fail(ErrorCode::kUnsupported, "serialize_image: unsupported cv::Mat type {}; use 8UC1, 8UC3, 8UC4 or 16UC1", image.type());
  }
}

}  // namespace

CloudLayout ouster_layout(bool ring_uint8) {
  using D = PointDatatype;
  using A = PointAttribute;
  CloudLayout layout{{{"x", D::kFloat32, A::kX}, {"y", D::kFloat32, A::kY}, {"z", D::kFloat32, A::kZ},
                      {"", D::kFloat32, A::kPadding}, {"intensity", D::kFloat32, A::kIntensity},
                      {"t", D::kUint32, A::kTime}, {"reflectivity", D::kUint16, A::kPadding}},
                     1.0, false, 1, true};
  layout.fields.push_back({"ring", ring_uint8 ? D::kUint8 : D::kUint16, A::kRing});
  if (ring_uint8) layout.fields.push_back({"", D::kUint8, A::kPadding});
  for (CloudField f : {CloudField{"ambient", D::kUint16, A::kPadding}, CloudField{"", D::kUint16, A::kPadding},
                       CloudField{"range", D::kUint32, A::kPadding}, CloudField{"", D::kFloat64, A::kPadding},
                       CloudField{"", D::kUint32, A::kPadding}}) {
    layout.fields.push_back(f);
  }
  return layout;  // point_step 48 as the Ouster driver
}

CloudLayout velodyne_layout() {
  using D = PointDatatype;
  using A = PointAttribute;
  return {{{"x", D::kFloat32, A::kX}, {"y", D::kFloat32, A::kY}, {"z", D::kFloat32, A::kZ},
           {"intensity", D::kFloat32, A::kIntensity}, {"ring", D::kUint16, A::kRing}, {"", D::kUint16, A::kPadding},
           {"time", D::kFloat32, A::kTime}},
          1e-9, false, 1, true};
}

CloudLayout hesai_layout() {
  using D = PointDatatype;
  using A = PointAttribute;
  return {{{"x", D::kFloat32, A::kX}, {"y", D::kFloat32, A::kY}, {"z", D::kFloat32, A::kZ},
           {"intensity", D::kFloat32, A::kIntensity}, {"timestamp", D::kFloat64, A::kTime},
           {"ring", D::kUint16, A::kRing}},
          1e-9, true, 1, true};
}

CloudLayout livox_pointcloud2_layout() {
  using D = PointDatatype;
  using A = PointAttribute;
  return {{{"x", D::kFloat32, A::kX}, {"y", D::kFloat32, A::kY}, {"z", D::kFloat32, A::kZ},
           {"intensity", D::kFloat32, A::kIntensity}, {"tag", D::kUint8, A::kPadding},
           {"line", D::kUint8, A::kRing}, {"", D::kUint16, A::kPadding}, {"offset_time", D::kUint32, A::kTime}},
          1.0, false, 1, true};
}

Bytes serialize_imu(const RosHeader& header, const ImuSample& sample, double accel_scale) {
  ByteWriter w(400);
  w.put_header(header);
  for (double v : {0.0, 0.0, 0.0, 1.0}) w.put(v);  // orientation (unknown: identity)
  w.put(-1.0);                                    // orientation_covariance[0] = -1: no estimate
  for (int i = 1; i < 9; ++i) w.put(0.0);
  for (int i = 0; i < 3; ++i) w.put(sample.gyro[i]);
  for (int i = 0; i < 9; ++i) w.put(0.0);
  for (int i = 0; i < 3; ++i) w.put(sample.accel[i] * accel_scale);
  for (int i = 0; i < 9; ++i) w.put(0.0);
  return w.take();
}

Bytes serialize_pointcloud2(const RosHeader& header, std::span<const LidarPoint> points, const CloudLayout& layout) {
  std::vector<std::uint32_t> offsets;
  std::uint32_t step = 0;
  for (const auto& f : layout.fields) {
    offsets.push_back(step);
    step += static_cast<std::uint32_t>(datatype_size(f.datatype));
  }
  const std::uint32_t height = std::max<std::uint32_t>(layout.height, 1);
  if (points.size() % height != 0) {
    fail(ErrorCode::kBadData, "serialize_pointcloud2: {} points do not fill {} rows", points.size(), height);
  }
  const auto width = static_cast<std::uint32_t>(points.size() / height);
  ByteWriter w(points.size() * step + 512);
  w.put_header(header);
  w.put(height);
  w.put(width);
  std::uint32_t named = 0;
  for (const auto& f : layout.fields) named += f.name.empty() ? 0U : 1U;
  w.put(named);
  for (std::size_t i = 0; i < layout.fields.size(); ++i) {
    if (layout.fields[i].name.empty()) continue;
    w.put_string(layout.fields[i].name);
    w.put(offsets[i]);
    w.put(static_cast<std::uint8_t>(layout.fields[i].datatype));
    w.put(std::uint32_t{1});
  }
  w.put(std::uint8_t{0});  // is_bigendian
  w.put(step);
  w.put(step * width);
  w.put(static_cast<std::uint32_t>(points.size() * step));
  const std::size_t data = w.size();
  w.resize(data + points.size() * step);
  std::memset(w.at(data), 0, points.size() * step);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::uint8_t* dst = w.at(data + i * step);
    for (std::size_t k = 0; k < layout.fields.size(); ++k) {
      const auto& f = layout.fields[k];
      store_value(dst + offsets[k], f.datatype, attribute_value(points[i], f.attribute, header.stamp, layout));
    }
  }
  w.put(static_cast<std::uint8_t>(layout.dense ? 1 : 0));
  return w.take();
}

Bytes serialize_livox_custom(const RosHeader& header, std::span<const LidarPoint> points, std::uint8_t lidar_id) {
  ByteWriter w(points.size() * 19 + 64);
  w.put_header(header);
  w.put(static_cast<std::uint64_t>(header.stamp));  // timebase (ns)
  w.put(static_cast<std::uint32_t>(points.size()));
  w.put(lidar_id);
  for (int i = 0; i < 3; ++i) w.put(std::uint8_t{0});
  w.put(static_cast<std::uint32_t>(points.size()));
  for (const auto& p : points) {
    w.put(static_cast<std::uint32_t>(std::max(p.offset_ns, 0)));
    w.put(p.x);
    w.put(p.y);
    w.put(p.z);
    w.put(static_cast<std::uint8_t>(std::clamp(std::lround(p.intensity), 0L, 255L)));
    w.put(std::uint8_t{0x10});  // tag: normal return
    w.put(static_cast<std::uint8_t>(p.ring));
  }
  return w.take();
}

Bytes serialize_image(const RosHeader& header, const cv::Mat& image, const std::string& encoding) {
  const std::string enc = encoding.empty() ? encoding_for(image) : encoding;
  const auto row_bytes = static_cast<std::uint32_t>(image.cols * image.elemSize());
  ByteWriter w(static_cast<std::size_t>(row_bytes) * image.rows + 128);
  w.put_header(header);
  w.put(static_cast<std::uint32_t>(image.rows));
  w.put(static_cast<std::uint32_t>(image.cols));
  w.put_string(enc);
  w.put(std::uint8_t{0});  // is_bigendian
  w.put(row_bytes);
  w.put(row_bytes * static_cast<std::uint32_t>(image.rows));
  for (int r = 0; r < image.rows; ++r) w.put_bytes(image.ptr(r), row_bytes);
  return w.take();
}

Bytes serialize_compressed_image(const RosHeader& header, const cv::Mat& image, const std::string& format,
                                 int jpeg_quality) {
  if (format != "jpeg" && format != "png") {
    fail(ErrorCode::kUnsupported, "serialize_compressed_image: format '{}' unsupported; use jpeg or png", format);
  }
  std::vector<std::uint8_t> buf;
  const std::vector<int> params = format == "jpeg" ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, jpeg_quality}
                                                   : std::vector<int>{};
  cv::imencode(format == "jpeg" ? ".jpg" : ".png", image, buf, params);
  const std::string enc = image.channels() == 1 ? "mono8" : "bgr8";
  ByteWriter w(buf.size() + 128);
  w.put_header(header);
  w.put_string(enc + "; " + format + " compressed " + enc);
  w.put(static_cast<std::uint32_t>(buf.size()));
  w.put_bytes(buf.data(), buf.size());
  return w.take();
}

Bytes serialize_navsatfix(const RosHeader& header, const NavSatFixData& fix) {
  ByteWriter w(200);
  w.put_header(header);
  w.put(fix.status);
  w.put(fix.service);
  w.put(fix.latitude_deg);
  w.put(fix.longitude_deg);
  w.put(fix.altitude_m);
  for (int i = 0; i < 9; ++i) w.put(i % 4 == 0 ? 0.0004 : 0.0);
  w.put(std::uint8_t{2});  // COVARIANCE_TYPE_DIAGONAL_KNOWN
  return w.take();
}

VelodynePacket make_vlp16_packet(TimeNs stamp, const std::array<Vlp16Block, 12>& blocks, std::uint32_t timestamp_us) {
  VelodynePacket packet;
  packet.stamp = stamp;
  std::uint8_t* d = packet.data.data();
  for (std::size_t b = 0; b < 12; ++b) {
    std::uint8_t* block = d + b * 100;
    block[0] = 0xFF;
    block[1] = 0xEE;
    std::memcpy(block + 2, &blocks[b].azimuth_centideg, 2);
    for (std::size_t k = 0; k < 32; ++k) {
      std::memcpy(block + 4 + k * 3, &blocks[b].distance_2mm[k], 2);
      block[4 + k * 3 + 2] = blocks[b].intensity[k];
    }
  }
  std::memcpy(d + 1200, &timestamp_us, 4);
  d[1204] = 0x37;
  d[1205] = 0x22;
  return packet;
}

Bytes serialize_velodyne_scan(const RosHeader& header, std::span<const VelodynePacket> packets) {
  ByteWriter w(packets.size() * 1214 + 64);
  w.put_header(header);
  w.put(static_cast<std::uint32_t>(packets.size()));
  for (const auto& p : packets) {
    w.put_time(p.stamp);
    w.put_bytes(p.data.data(), p.data.size());
  }
  return w.take();
}

}  // namespace hylivo::io
