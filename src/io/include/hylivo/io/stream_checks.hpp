#pragma once
// Opening checks of SensorStream: configured topics exist in the bags and
// carry a supported message type.
#include <string>
#include <vector>

#include <hylivo/io/bag_reader.hpp>

namespace hylivo::io {

enum class SensorRole { kImu, kLidar, kCamera };
enum class MessageKind { kImu, kPointCloud2, kLivoxCustom, kVelodyneScan, kImage, kCompressedImage, kNavSatFix, kOther };

/// Message kind of a datatype (kOther for anything hylivo does not decode).
MessageKind message_kind(const std::string& datatype);

/// Throws kTopic when `topic` (config key `key`) is in none of the bags (naming
/// the topics that exist), or carries a type that does not fit the role, and
/// kUnsupported for a type hylivo cannot decode or a md5 that differs from the
/// known definition.
void check_topic(const std::vector<const BagReader*>& bags, const std::string& topic, const std::string& key,
                 SensorRole role);

}  // namespace hylivo::io
