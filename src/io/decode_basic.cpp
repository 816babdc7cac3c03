#include <cmath>

#include <hylivo/io/decoders.hpp>

#include "byte_reader.hpp"

namespace hylivo::io {

using detail::ByteReader;

namespace {
Eigen::Vector3d get_vector3(ByteReader& r) {
  const double x = r.get<double>();
  const double y = r.get<double>();
  const double z = r.get<double>();
  return {x, y, z};
}
}  // namespace

TimeNs decode_header_stamp(std::span<const std::uint8_t> bytes) {
  ByteReader r(bytes, "message header");
  return r.get_header_stamp();
}

void decode_imu(std::span<const std::uint8_t> bytes, double accel_scale, ImuSample& out) {
  ByteReader r(bytes, "sensor_msgs/Imu");
  out.stamp = r.get_header_stamp();
  r.skip(4 * 8 + 9 * 8);  // orientation + covariance
  out.gyro = get_vector3(r);
  r.skip(9 * 8);
  out.accel = get_vector3(r) * accel_scale;
  r.skip(9 * 8);
  if (!out.gyro.allFinite() || !out.accel.allFinite()) {
    fail(ErrorCode::kNonFinite, "sensor_msgs/Imu at {:.9f} s has NaN/Inf angular velocity or acceleration; "
         "the IMU data is invalid (check the driver or cut this part of the bag)", to_seconds(out.stamp));
  }
}

void decode_navsatfix(std::span<const std::uint8_t> bytes, NavSatFix& out) {
  ByteReader r(bytes, "sensor_msgs/NavSatFix");
  out.stamp = r.get_header_stamp();
  out.status = r.get<std::int8_t>();
  (void)r.get<std::uint16_t>();
  out.latitude_deg = r.get<double>();
  out.longitude_deg = r.get<double>();
  out.altitude_m = r.get<double>();
  r.skip(9 * 8 + 1);
}

}  // namespace hylivo::io
