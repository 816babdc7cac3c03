// Downloads with libcurl (Debian libcurl4-openssl-dev): redirects followed
// (GitHub serves release assets and raw files through redirects), HTTP errors
// are errors, a body shorter than its Content-Length is an error, and a
// progress bar is drawn on stderr when it is a terminal.
#include <hylivo/models/download.hpp>

#include <cstdio>
#include <memory>
#include <mutex>

#include <curl/curl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <hylivo/common/error.hpp>

namespace hylivo::models {

namespace {

constexpr std::string_view kUnreachable = "cannot reach ";

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
struct CurlCleanup {
  void operator()(CURL* c) const { curl_easy_cleanup(c); }
};

struct Transfer {
  std::FILE* out = nullptr;
  bool write_failed = false;
  bool draw = false;
  std::string label;
  int last_permille = -1;
  curl_off_t last_bytes = 0;
};

std::size_t on_data(char* data, std::size_t size, std::size_t count, void* user) {
  auto* t = static_cast<Transfer*>(user);
  const std::size_t n = size * count;
  if (std::fwrite(data, 1, n, t->out) != n) {
    t->write_failed = true;
    return 0;  // makes curl stop with CURLE_WRITE_ERROR
  }
  return n;
}

std::string megabytes(curl_off_t bytes) { return fmt::format("{:.1f} MB", static_cast<double>(bytes) / 1e6); }

int on_progress(void* user, curl_off_t total, curl_off_t now, curl_off_t /*ultotal*/, curl_off_t /*ulnow*/) {
  auto* t = static_cast<Transfer*>(user);
  if (!t->draw || now == t->last_bytes) return 0;
  t->last_bytes = now;
  constexpr int kWidth = 30;
  if (total > 0) {
    const int permille = static_cast<int>(1000 * now / total);
    if (permille == t->last_permille) return 0;
    t->last_permille = permille;
    const int filled = permille * kWidth / 1000;
    fmt::print(stderr, "\r{} [{}{}] {:3d} % {} / {}", t->label, std::string(static_cast<std::size_t>(filled), '#'),
               std::string(static_cast<std::size_t>(kWidth - filled), '.'), permille / 10, megabytes(now),
               megabytes(total));
  } else {
    fmt::print(stderr, "\r{} {}", t->label, megabytes(now));
  }
  std::fflush(stderr);
  return 0;
}

void global_init() {
  static std::once_flag once;
  std::call_once(once, [] { curl_global_init(CURL_GLOBAL_DEFAULT); });
}

bool is_connection_error(CURLcode code) {
  return code == CURLE_COULDNT_RESOLVE_HOST || code == CURLE_COULDNT_RESOLVE_PROXY || code == CURLE_COULDNT_CONNECT ||
         code == CURLE_OPERATION_TIMEDOUT || code == CURLE_SSL_CONNECT_ERROR || code == CURLE_SEND_ERROR ||
         code == CURLE_RECV_ERROR;
}

}  // namespace

bool is_unreachable_error(const std::string& message) { return message.rfind(kUnreachable, 0) == 0; }

void download(const std::string& url, const std::filesystem::path& file, const DownloadOptions& options) {
  global_init();
  std::unique_ptr<std::FILE, FileCloser> out(std::fopen(file.c_str(), "wb"));
  if (!out) fail(ErrorCode::kIo, "cannot write '{}' (is the folder writable?)", file.string());
  std::unique_ptr<CURL, CurlCleanup> curl(curl_easy_init());
  if (!curl) fail(ErrorCode::kInternal, "libcurl could not start a transfer");
  Transfer t;
  t.out = out.get();
  t.draw = options.progress && isatty(STDERR_FILENO) == 1;
  t.label = options.label;
  char error[CURL_ERROR_SIZE] = {0};
  CURL* c = curl.get();
  curl_easy_setopt(c, CURLOPT_URL, url.c_str());
  curl_easy_setopt(c, CURLOPT_FOLLOWLOCATION, 1L);
  curl_easy_setopt(c, CURLOPT_MAXREDIRS, 10L);
  curl_easy_setopt(c, CURLOPT_FAILONERROR, 1L);
  curl_easy_setopt(c, CURLOPT_ERRORBUFFER, error);
  curl_easy_setopt(c, CURLOPT_USERAGENT, "hylivo-models/0.1");
  curl_easy_setopt(c, CURLOPT_CONNECTTIMEOUT, options.connect_timeout_s);
  curl_easy_setopt(c, CURLOPT_LOW_SPEED_LIMIT, 1L);
  curl_easy_setopt(c, CURLOPT_LOW_SPEED_TIME, options.stall_timeout_s);
  curl_easy_setopt(c, CURLOPT_WRITEFUNCTION, &on_data);
  curl_easy_setopt(c, CURLOPT_WRITEDATA, &t);
  curl_easy_setopt(c, CURLOPT_NOPROGRESS, 0L);
  curl_easy_setopt(c, CURLOPT_XFERINFOFUNCTION, &on_progress);
  curl_easy_setopt(c, CURLOPT_XFERINFODATA, &t);
  const CURLcode code = curl_easy_perform(c);
  if (t.draw && t.last_bytes > 0) fmt::print(stderr, "\n");
  long status = 0;
  curl_easy_getinfo(c, CURLINFO_RESPONSE_CODE, &status);
  const std::string detail = error[0] != '\0' ? std::string(error) : std::string(curl_easy_strerror(code));
  if (t.write_failed || code == CURLE_WRITE_ERROR) {
    fail(ErrorCode::kIo, "cannot write the download of {} to '{}' (disk full?)", url, file.string());
  }
  if (code == CURLE_HTTP_RETURNED_ERROR) fail(ErrorCode::kModelMissing, "{} answered HTTP {}", url, status);
  if (is_connection_error(code)) fail(ErrorCode::kModelMissing, "{}{} ({})", kUnreachable, url, detail);
  if (code == CURLE_PARTIAL_FILE) {
    fail(ErrorCode::kModelMissing, "the download of {} ended early ({}): truncated", url, detail);
  }
  if (code != CURLE_OK) fail(ErrorCode::kModelMissing, "the download of {} failed: {}", url, detail);
  if (std::fflush(out.get()) != 0 || std::ferror(out.get()) != 0) {
    fail(ErrorCode::kIo, "cannot write the download of {} to '{}' (disk full?)", url, file.string());
  }
}

}  // namespace hylivo::models
