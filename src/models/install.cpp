#include <hylivo/models/install.hpp>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <string>
#include <system_error>

#include <fmt/format.h>
#include <unistd.h>

#include <hylivo/common/error.hpp>
#include <hylivo/models/convert.hpp>
#include <hylivo/models/download.hpp>

namespace hylivo::models {

namespace {

namespace fs = std::filesystem;
using features::ModelConversion;
using features::ModelSpec;

constexpr std::string_view kStagingPrefix = ".staging-";

void log(const InstallOptions& o, const std::string& line) {
  if (o.log) o.log(line);
}

fs::path cache_of(const InstallOptions& o) {
  fs::path cache = o.cache.empty() ? features::user_model_cache() : o.cache;
  if (cache.empty()) {
    fail(ErrorCode::kIo, "no user cache folder: set XDG_CACHE_HOME or HOME (models install into "
                         "$XDG_CACHE_HOME/hylivo/models)");
  }
  return cache;
}

// Staging folders of processes that no longer run (a fetch interrupted by Ctrl-C).
void remove_stale_staging(const fs::path& cache) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(cache, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(kStagingPrefix, 0) != 0) continue;
    const long pid = std::strtol(name.c_str() + kStagingPrefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
  }
}

// A private folder inside the cache (the same file system as the destination,
// so that installing is one rename), removed with its contents whatever happens.
class Staging {
 public:
  explicit Staging(const fs::path& cache) {
    static std::atomic<int> counter{0};
    std::error_code ec;
    fs::create_directories(cache, ec);
    if (ec) fail(ErrorCode::kIo, "cannot create the model cache '{}': {}", cache.string(), ec.message());
    remove_stale_staging(cache);
    dir_ = cache / fmt::format("{}{}-{}", kStagingPrefix, ::getpid(), counter++);
    fs::create_directory(dir_, ec);
    if (ec) fail(ErrorCode::kIo, "cannot write to the model cache '{}': {}", cache.string(), ec.message());
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  ~Staging() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  [[nodiscard]] const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string expected_sha256(const ModelSpec& spec, const fs::path& source, const InstallOptions& o) {
  if (!o.sha256.empty()) {
    const std::string hex = lower(o.sha256);
    if (hex.size() != 64 || hex.find_first_not_of("0123456789abcdef") != std::string::npos) {
      fail(ErrorCode::kUsage, "--sha256 '{}' is not 64 hexadecimal digits", o.sha256);
    }
    return hex;
  }
  // The published checksum is that of the official download, not of a converted file.
  const bool official_format = spec.conversion == ModelConversion::kNone || is_checkpoint(source);
  return official_format ? std::string(spec.sha256) : std::string();
}

// Verifies, converts, validates `source` (a file inside `staging`) and moves the result into the cache.
InstallResult install_staged(const ModelSpec& spec, const fs::path& source, const std::string& origin,
                             const Staging& staging, const fs::path& cache, const InstallOptions& o) {
  InstallResult r;
  r.source_sha256 = features::sha256_file(source);
  const std::string expected = expected_sha256(spec, source, o);
  if (!expected.empty()) {
    if (r.source_sha256 != expected) {
      fail(ErrorCode::kModelMissing,
           "{}: {} has sha256 {}, expected {}: corrupt or not the official file; nothing was installed", spec.key,
           origin, r.source_sha256, expected);
    }
    r.verified = true;
    log(o, fmt::format("{}: sha256 {} verified", spec.key, r.source_sha256));
  } else {
    log(o, fmt::format("{}: sha256 {} (no published checksum to compare with; pass --sha256 to check one)", spec.key,
                       r.source_sha256));
  }
  fs::path ready = source;
  if (is_checkpoint(source)) {
    if (spec.conversion == ModelConversion::kNone) {
      fail(ErrorCode::kModelMissing, "{}: {} is a PyTorch checkpoint, but hylivo reads {} as {}", spec.key, origin,
           spec.key, fs::path(spec.file).extension().string());
    }
    ready = staging.dir() / fs::path(spec.file).filename();
    log(o, fmt::format("{}: converting {} to {}", spec.key, source.filename().string(), ready.filename().string()));
    convert_checkpoint(spec.conversion, source, ready);
  }
  validate_model(spec, ready);
  r.path = cache / spec.file;
  std::error_code ec;
  fs::create_directories(r.path.parent_path(), ec);
  if (!ec) fs::rename(ready, r.path, ec);
  if (ec) fail(ErrorCode::kIo, "cannot write '{}': {}", r.path.string(), ec.message());
  r.size = fs::file_size(r.path);
  return r;
}

}  // namespace

bool is_checkpoint(const fs::path& file) {
  const std::string ext = lower(file.extension().string());
  return ext == ".pth" || ext == ".pt" || ext == ".ckpt" || ext == ".tar";
}

const ModelSpec* model_for_file(const fs::path& file) {
  const std::string name = file.filename().string();
  for (const ModelSpec& spec : features::model_specs()) {
    if ((!spec.url.empty() && spec.download_name() == name) || fs::path(spec.file).filename() == name) return &spec;
  }
  return nullptr;
}

InstallResult fetch_model(const ModelSpec& spec, const InstallOptions& options) {
  const std::string url = options.url.empty() ? std::string(spec.url) : options.url;
  if (url.empty()) {
    fail(ErrorCode::kConfig, "{} ships with hylivo ({}), there is nothing to fetch", spec.key,
         (features::repository_models() / spec.file).string());
  }
  const fs::path cache = cache_of(options);
  const Staging staging(cache);
  std::string name = url.substr(url.rfind('/') + 1);
  name = name.substr(0, name.find_first_of("?#"));
  if (name.empty()) name = std::string(spec.download_name());
  const fs::path file = staging.dir() / name;
  log(options, fmt::format("{}: downloading {}", spec.key, url));
  try {
    download(url, file, {std::string(spec.key), options.progress});
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kModelMissing) throw;
    fail(ErrorCode::kModelMissing, "{}: {}; to install it by hand, download {} elsewhere and run: hylivo models import "
         "{} --name {}", spec.key, e.what(), url, name, spec.key);
  }
  return install_staged(spec, file, url, staging, cache, options);
}

InstallResult import_model(const ModelSpec& spec, const fs::path& file, const InstallOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) fail(ErrorCode::kFileNotFound, "'{}' does not exist or is not a file", file.string());
  const fs::path cache = cache_of(options);
  const Staging staging(cache);
  // A copy inside the cache first: the final step is then one rename on one file system.
  const fs::path copy = staging.dir() / file.filename();
  fs::copy_file(file, copy, ec);
  if (ec) fail(ErrorCode::kIo, "cannot copy '{}' into the model cache '{}': {}", file.string(), cache.string(), ec.message());
  return install_staged(spec, copy, file.string(), staging, cache, options);
}

}  // namespace hylivo::models
