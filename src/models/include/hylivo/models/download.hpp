#pragma once
// One HTTP(S) download into a file (libcurl). Errors say which URL failed and
// why, in one line: unreachable host, HTTP status, truncated transfer.
#include <filesystem>
#include <string>

namespace hylivo::models {

struct DownloadOptions {
  std::string label;          ///< shown before the progress bar (e.g. the model name)
  bool progress = true;       ///< progress bar on stderr when it is a terminal
  long connect_timeout_s = 20;
  long stall_timeout_s = 60;  ///< abort when less than 1 byte/s arrives for this long
};

/// Writes the body of `url` to `file` (created or truncated). Throws
/// hylivo::Error(kModelMissing) when the host cannot be reached, the server
/// answers an HTTP error, or the transfer ends early; kIo when `file` cannot
/// be written. On error `file` may hold a partial body: the caller removes it.
void download(const std::string& url, const std::filesystem::path& file, const DownloadOptions& options);

/// True when the error of a download is about reaching the server at all (offline).
bool is_unreachable_error(const std::string& message);

}  // namespace hylivo::models
