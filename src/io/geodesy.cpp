#include <cmath>
#include <numbers>

#include <hylivo/io/trajectory_io.hpp>

namespace hylivo::io {
namespace {
constexpr double kWgs84A = 6378137.0;                 // semi-major axis (m)
constexpr double kWgs84F = 1.0 / 298.257223563;       // flattening
constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);  // first eccentricity squared
constexpr double deg2rad(double d) { return d * std::numbers::pi / 180.0; }
}  // namespace

Eigen::Vector3d geodetic_to_ecef(double lat_deg, double lon_deg, double alt_m) {
  const double lat = deg2rad(lat_deg);
  const double lon = deg2rad(lon_deg);
  const double s = std::sin(lat);
  const double n = kWgs84A / std::sqrt(1.0 - kWgs84E2 * s * s);
  return {(n + alt_m) * std::cos(lat) * std::cos(lon), (n + alt_m) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - kWgs84E2) + alt_m) * s};
}

Eigen::Vector3d ecef_to_enu(const Eigen::Vector3d& ecef, double lat0_deg, double lon0_deg, double alt0_m) {
  const Eigen::Vector3d d = ecef - geodetic_to_ecef(lat0_deg, lon0_deg, alt0_m);
  const double lat = deg2rad(lat0_deg);
  const double lon = deg2rad(lon0_deg);
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  return {-so * d.x() + co * d.y(), -sl * co * d.x() - sl * so * d.y() + cl * d.z(),
          cl * co * d.x() + cl * so * d.y() + sl * d.z()};
}

}  // namespace hylivo::io
