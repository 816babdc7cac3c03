#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <hylivo/io/decoders.hpp>

#include "byte_reader.hpp"

namespace hylivo::io {

using detail::ByteReader;

namespace {

struct EncodingInfo {
  int channels = 0;
  int bytes_per_channel = 0;
  int cv_type = 0;
  int to_bgr = -1;  ///< cv::COLOR_* conversion, -1 none
};

bool encoding_info(const std::string& enc, EncodingInfo& info) {
  if (enc == "mono8" || enc == "8UC1") info = {1, 1, CV_8UC1, -1};
  else if (enc == "mono16" || enc == "16UC1") info = {1, 2, CV_16UC1, -1};
  else if (enc == "bgr8" || enc == "8UC3") info = {3, 1, CV_8UC3, -1};
  else if (enc == "rgb8") info = {3, 1, CV_8UC3, cv::COLOR_RGB2BGR};
  else if (enc == "bgra8" || enc == "8UC4") info = {4, 1, CV_8UC4, cv::COLOR_BGRA2BGR};
  else if (enc == "rgba8") info = {4, 1, CV_8UC4, cv::COLOR_RGBA2BGR};
  else return false;
  return true;
}

void mono16_to_8(const std::uint8_t* src, int rows, int cols, std::size_t step, bool big_endian, cv::Mat& out) {
  out.create(rows, cols, CV_8UC1);
  const int hi = big_endian ? 0 : 1;  // the high byte of each sample
  for (int r = 0; r < rows; ++r) {
    const std::uint8_t* row = src + static_cast<std::size_t>(r) * step;
    auto* dst = out.ptr<std::uint8_t>(r);
    for (int c = 0; c < cols; ++c) dst[c] = row[2 * c + hi];
  }
}

}  // namespace

void decode_image(std::span<const std::uint8_t> bytes, ImageFrame& out) {
  ByteReader r(bytes, "sensor_msgs/Image");
  out.stamp = r.get_header_stamp();
  const auto height = r.get<std::uint32_t>();
  const auto width = r.get<std::uint32_t>();
  const std::string encoding = r.get_string();
  const bool big_endian = r.get<std::uint8_t>() != 0;
  const auto step = r.get<std::uint32_t>();
  const auto size = r.get_array_length(1);
  EncodingInfo info;
  if (!encoding_info(encoding, info)) {
    fail(ErrorCode::kUnsupported, "sensor_msgs/Image encoding '{}' is not supported (mono8, mono16, bgr8, rgb8, bgra8, "
         "rgba8); convert the topic or use its /compressed variant", encoding);
  }
  const std::uint64_t row_bytes = static_cast<std::uint64_t>(width) * info.channels * info.bytes_per_channel;
  if (width == 0 || height == 0 || width > 65536 || height > 65536 || step < row_bytes ||
      static_cast<std::uint64_t>(step) * height > size) {
    fail(ErrorCode::kBadData, "sensor_msgs/Image at {:.9f} s is inconsistent ({}x{} {}, step {}, {} data bytes); "
         "the message is damaged", to_seconds(out.stamp), width, height, encoding, step, size);
  }
  const std::uint8_t* data = r.take(size);
  const int rows = static_cast<int>(height);
  const int cols = static_cast<int>(width);
  if (info.bytes_per_channel == 2) {
    mono16_to_8(data, rows, cols, step, big_endian, out.image);
    return;
  }
  // cv::Mat header over the message bytes (read only), then copy/convert.
  const cv::Mat view(rows, cols, info.cv_type, const_cast<std::uint8_t*>(data), step);
  if (info.to_bgr < 0) {
    view.copyTo(out.image);
  } else {
    cv::cvtColor(view, out.image, info.to_bgr);
  }
}

void decode_compressed_image(std::span<const std::uint8_t> bytes, ImageFrame& out) {
  ByteReader r(bytes, "sensor_msgs/CompressedImage");
  out.stamp = r.get_header_stamp();
  const std::string format = r.get_string();
  const auto size = r.get_array_length(1);
  const std::uint8_t* data = r.take(size);
  const bool jpeg = size >= 3 && data[0] == 0xFF && data[1] == 0xD8 && data[2] == 0xFF;
  const bool png = size >= 8 && data[0] == 0x89 && data[1] == 'P' && data[2] == 'N' && data[3] == 'G';
  if (!jpeg && !png) {
    fail(ErrorCode::kUnsupported, "sensor_msgs/CompressedImage at {:.9f} s (format '{}') is neither JPEG nor PNG; "
         "only jpeg/png compressed images are supported", to_seconds(out.stamp), format);
  }
  const cv::Mat buf(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data));
  cv::Mat decoded = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  if (decoded.empty()) {
    fail(ErrorCode::kBadData, "sensor_msgs/CompressedImage at {:.9f} s: the {} data cannot be decoded (damaged)",
         to_seconds(out.stamp), jpeg ? "JPEG" : "PNG");
  }
  if (decoded.depth() == CV_16U) decoded.convertTo(decoded, CV_8U, 1.0 / 256.0);
  if (decoded.channels() == 4) {
    cv::cvtColor(decoded, out.image, cv::COLOR_BGRA2BGR);
  } else if (decoded.channels() == 1 || decoded.channels() == 3) {
    out.image = decoded;
  } else {
    fail(ErrorCode::kUnsupported, "sensor_msgs/CompressedImage at {:.9f} s has {} channels; expected 1, 3 or 4",
         to_seconds(out.stamp), decoded.channels());
  }
}

}  // namespace hylivo::io
