#pragma once
// Errors: libraries throw hylivo::Error with a category and a message that says
// what is wrong and how to fix it; only main() turns it into one line and an
// exit code (see apps/hylivo/main.cpp).
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace hylivo {

/// Exit codes of the hylivo command, one per error category (documented in the README).
enum class ErrorCode : int {
  kUsage = 2,            ///< bad command line
  kConfig = 3,           ///< invalid configuration file / key / value
  kFileNotFound = 4,     ///< a named input file does not exist
  kBadBag = 5,           ///< not a bag, truncated, corrupt
  kTopic = 6,            ///< topic missing in the bag / wrong message type
  kUnsupported = 7,      ///< unsupported message type, encoding, field layout
  kBadData = 8,          ///< NaN/Inf, time going backwards, empty or wrong-sized data
  kModelMissing = 9,     ///< model weights missing or unreadable
  kDiverged = 10,        ///< the estimator diverged and stopped
  kIo = 11,              ///< cannot write output
  kTimeOrder = 12,       ///< input time stamps going backwards, jumping or duplicated
  kEmptyScan = 13,       ///< a LiDAR scan without any valid point
  kImageSize = 14,       ///< an image whose size differs from the camera calibration
  kMissingField = 15,    ///< a PointCloud2 without the fields hylivo needs (x, y, z, time)
  kNonFinite = 16,       ///< NaN/Inf sensor values
  kInternal = 70,        ///< a bug: please report
};

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  [[nodiscard]] ErrorCode code() const noexcept { return code_; }

 private:
  ErrorCode code_;
};

template <typename... Args>
[[noreturn]] void fail(ErrorCode code, fmt::format_string<Args...> format, Args&&... args) {
  throw Error(code, fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace hylivo
