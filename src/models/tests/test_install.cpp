// Installing weights into the user cache: fetch from a local HTTP server on
// 127.0.0.1 (success, wrong checksum, truncated body, 404, unreachable host)
// and import from a file; every failure leaves no file in the cache.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <hylivo/common/error.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/glue/random_weights.hpp>
#include <hylivo/models/install.hpp>

#include "http_server.hpp"

namespace hylivo::models {
namespace {

namespace fs = std::filesystem;
using testing::LocalHttpServer;

/// A small SuperGlue state dict (random weights, official names) as safetensors bytes.
std::string superglue_file() {
  const glue::TensorMap map = glue::random_superglue_tensors({64, 1}, 7);
  nlohmann::json header = nlohmann::json::object();
  std::string data;
  for (const auto& [name, t] : map.tensors) {
    const std::size_t begin = data.size();
    data.append(reinterpret_cast<const char*>(t.values.data()), t.values.size() * sizeof(float));
    header[name] = {{"dtype", "F32"}, {"shape", t.shape}, {"data_offsets", {begin, data.size()}}};
  }
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  std::string file(8, '\0');
  const std::uint64_t n = text.size();
  for (int i = 0; i < 8; ++i) file[static_cast<std::size_t>(i)] = static_cast<char>((n >> (8 * i)) & 0xFF);
  return file + text + data;
}

std::string sha256_of(const std::string& bytes) {
  return features::sha256_hex({reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()});
}

std::vector<fs::path> files_under(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); ++it) {
    if (it->is_regular_file()) out.push_back(it->path());
  }
  return out;
}

class Install : public ::testing::Test {
 protected:
  void SetUp() override {
    cache_ = fs::path(HYLIVO_BINARY_DIR) / "test_models_install" /
             ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(cache_);
    options_.cache = cache_;
    options_.progress = false;
  }

  /// Runs `f`, expects a kModelMissing error whose message holds every fragment, and an empty cache.
  template <class F>
  void expect_failure(F f, std::initializer_list<std::string> fragments) {
    try {
      f();
      ADD_FAILURE() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kModelMissing) << e.what();
      const std::string msg = e.what();
      for (const auto& fragment : fragments) EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    }
    EXPECT_TRUE(files_under(cache_).empty()) << "left behind: " << files_under(cache_).front();
  }

  const features::ModelSpec& outdoor_ = features::model_spec("superglue_outdoor");
  fs::path cache_;
  InstallOptions options_;
};

TEST_F(Install, FetchVerifiesAndInstallsExactlyOneFile) {
  const std::string body = superglue_file();
  const LocalHttpServer server({{"/superglue_outdoor.safetensors", body}});
  options_.url = server.url("/superglue_outdoor.safetensors");
  options_.sha256 = sha256_of(body);
  std::vector<std::string> lines;
  options_.log = [&](const std::string& line) { lines.push_back(line); };
  const InstallResult r = fetch_model(outdoor_, options_);
  EXPECT_EQ(r.path, cache_ / "superglue/superglue_outdoor.safetensors");
  EXPECT_TRUE(r.verified);
  EXPECT_EQ(r.source_sha256, sha256_of(body));
  EXPECT_EQ(r.size, body.size());
  EXPECT_EQ(features::sha256_file(r.path), sha256_of(body));
  EXPECT_EQ(files_under(cache_), std::vector<fs::path>{r.path});
  ASSERT_GE(lines.size(), 2U);
  EXPECT_NE(lines[0].find(options_.url), std::string::npos) << lines[0];
  EXPECT_NE(lines[1].find("verified"), std::string::npos) << lines[1];
  // Fetched again over an installed file: replaced in place, still one file.
  (void)fetch_model(outdoor_, options_);
  EXPECT_EQ(files_under(cache_).size(), 1U);
}

TEST_F(Install, WrongChecksumInstallsNothing) {
  const LocalHttpServer server({{"/superglue_outdoor.safetensors", superglue_file()}});
  options_.url = server.url("/superglue_outdoor.safetensors");
  options_.sha256 = std::string(64, '0');
  expect_failure([&] { (void)fetch_model(outdoor_, options_); },
                 {"superglue_outdoor", "expected " + std::string(64, '0'), "nothing was installed"});
}

TEST_F(Install, TruncatedDownloadInstallsNothing) {
  const LocalHttpServer server({{"/superglue_outdoor.safetensors", superglue_file()}});
  options_.url = server.url("/truncated/superglue_outdoor.safetensors");
  expect_failure([&] { (void)fetch_model(outdoor_, options_); },
                 {"truncated", options_.url, "hylivo models import superglue_outdoor.safetensors"});
}

TEST_F(Install, HttpErrorNamesTheStatusAndTheManualWay) {
  const LocalHttpServer server({});
  options_.url = server.url("/superglue_outdoor.pth");
  expect_failure([&] { (void)fetch_model(outdoor_, options_); },
                 {"HTTP 404", options_.url, "hylivo models import superglue_outdoor.pth --name superglue_outdoor"});
}

TEST_F(Install, UnreachableHostSaysWhichUrl) {
  options_.url = "http://127.0.0.1:" + std::to_string(LocalHttpServer::closed_port()) + "/superglue_outdoor.pth";
  expect_failure([&] { (void)fetch_model(outdoor_, options_); },
                 {"cannot reach " + options_.url, "download " + options_.url + " elsewhere",
                  "hylivo models import superglue_outdoor.pth"});
}

TEST_F(Install, AModelThatShipsHasNothingToFetch) {
  try {
    (void)fetch_model(features::model_spec("xfeat"), options_);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    EXPECT_NE(std::string(e.what()).find("ships with hylivo"), std::string::npos) << e.what();
  }
}

TEST_F(Install, ImportLoadsTheFileBeforeInstallingIt) {
  const fs::path dir = cache_.parent_path() / "import_sources";
  fs::create_directories(dir);
  const fs::path good = dir / "superglue_outdoor.safetensors";
  std::ofstream(good, std::ios::binary) << superglue_file();
  const fs::path junk = dir / "junk.safetensors";
  std::ofstream(junk, std::ios::binary) << "not a safetensors file at all";
  expect_failure([&] { (void)import_model(outdoor_, junk, options_); },
                 {"junk.safetensors is not a usable superglue_outdoor model", "nothing was installed"});
  // A SuperGlue file is not a LightGlue model.
  expect_failure([&] { (void)import_model(features::model_spec("superpoint_lightglue"), good, options_); },
                 {"not a usable superpoint_lightglue model"});
  const InstallResult r = import_model(outdoor_, good, options_);
  EXPECT_FALSE(r.verified);  // no checksum is published for superglue_outdoor.pth
  EXPECT_EQ(files_under(cache_), std::vector<fs::path>{cache_ / "superglue/superglue_outdoor.safetensors"});
  EXPECT_TRUE(fs::exists(good)) << "the source stays";
}

TEST_F(Install, PublishedChecksumAppliesToTheOfficialCheckpoint) {
  // superpoint_lightglue.pth has a published sha256: a different .pth is refused before any conversion.
  const fs::path fake = cache_.parent_path() / "import_sources" / "superpoint_lightglue.pth";
  fs::create_directories(fake.parent_path());
  std::ofstream(fake, std::ios::binary) << "PK not the official checkpoint";
  const auto& spec = features::model_spec("superpoint_lightglue");
  expect_failure([&] { (void)import_model(spec, fake, options_); }, {"expected " + std::string(spec.sha256)});
}

TEST_F(Install, FileNamesTellTheModel) {
  EXPECT_EQ(model_for_file("/x/superglue_outdoor.pth"), &outdoor_);
  EXPECT_EQ(model_for_file("superglue_indoor.safetensors"), &features::model_spec("superglue_indoor"));
  EXPECT_EQ(model_for_file("superpoint_v1.pth"), &features::model_spec("superpoint"));
  EXPECT_EQ(model_for_file("superpoint_lightglue.pth"), &features::model_spec("superpoint_lightglue"));
  EXPECT_EQ(model_for_file("weights.bin"), nullptr);
  EXPECT_TRUE(is_checkpoint("a.PTH"));
  EXPECT_FALSE(is_checkpoint("a.safetensors"));
}

TEST_F(Install, TheUserCacheIsSearchedBeforeTheRepository) {
  const fs::path xdg = cache_ / "xdg";
  ::setenv("XDG_CACHE_HOME", xdg.c_str(), 1);
  EXPECT_EQ(features::user_model_cache(), xdg / "hylivo/models");
  const fs::path good = cache_.parent_path() / "import_sources" / "superglue_outdoor.safetensors";
  fs::create_directories(good.parent_path());
  std::ofstream(good, std::ios::binary) << superglue_file();
  options_.cache.clear();  // the default: the user cache
  const InstallResult r = import_model(outdoor_, good, options_);
  EXPECT_EQ(r.path, xdg / "hylivo/models/superglue/superglue_outdoor.safetensors");
  EXPECT_EQ(features::find_model("superglue_outdoor", {}), r.path);
  ::unsetenv("XDG_CACHE_HOME");
}

}  // namespace
}  // namespace hylivo::models
