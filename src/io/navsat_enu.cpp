#include <cmath>

#include <hylivo/common/error.hpp>
#include <hylivo/io/bag_reader.hpp>
#include <hylivo/io/decoders.hpp>
#include <hylivo/io/message_types.hpp>
#include <hylivo/io/trajectory_io.hpp>

namespace hylivo::io {

std::vector<StampedPose> read_navsatfix_enu(const std::vector<std::filesystem::path>& bags, const std::string& topic) {
  std::vector<StampedPose> poses;
  bool have_origin = false;
  NavSatFix origin;
  for (const auto& path : bags) {
    BagReader reader(path, {topic});
    bool found = false;
    for (const auto& c : reader.connections()) {
      if (c.topic != topic) continue;
      found = true;
      if (c.datatype != msg::kNavSatFix.datatype) {
        fail(ErrorCode::kTopic, "ground-truth topic '{}' in '{}' carries {}, expected sensor_msgs/NavSatFix", topic,
             path.string(), c.datatype);
      }
    }
    if (!found) {
      fail(ErrorCode::kTopic, "ground-truth topic '{}' is not in '{}'; check `hylivo info` for the RTK topic", topic,
           path.string());
    }
    BagMessage m;
    NavSatFix fix;
    while (reader.next(m)) {
      decode_navsatfix(m.data, fix);
      if (fix.status < 0 || !std::isfinite(fix.latitude_deg) || !std::isfinite(fix.longitude_deg) ||
          !std::isfinite(fix.altitude_m)) {
        continue;
      }
      if (!have_origin) {
        origin = fix;
        have_origin = true;
      }
      StampedPose pose;
      pose.stamp = fix.stamp;
      pose.p_world_body = ecef_to_enu(geodetic_to_ecef(fix.latitude_deg, fix.longitude_deg, fix.altitude_m),
                                      origin.latitude_deg, origin.longitude_deg, origin.altitude_m);
      if (!poses.empty() && pose.stamp <= poses.back().stamp) continue;  // repeated fixes
      poses.push_back(pose);
    }
  }
  if (poses.empty()) {
    fail(ErrorCode::kBadData, "no valid NavSatFix on '{}' in the bag(s) (all without fix or NaN)", topic);
  }
  return poses;
}

}  // namespace hylivo::io
