#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <string>

#include <hylivo/common/error.hpp>
#include <hylivo/features/models.hpp>
#include <hylivo/features/registry.hpp>

namespace hylivo::features {
namespace {

std::filesystem::path fake_models_dir(const std::string& name) {
  const auto dir = std::filesystem::path(HYLIVO_BINARY_DIR) / "test_models" / name;
  std::filesystem::create_directories(dir / "superglue");
  std::ofstream(dir / "superglue/superglue_outdoor.safetensors") << "abc";
  return dir;
}

TEST(Models, Sha256KnownVectors) {
  const std::string abc = "abc";
  EXPECT_EQ(sha256_hex({reinterpret_cast<const std::uint8_t*>(abc.data()), abc.size()}),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex({}), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  const std::string two_blocks(1000, 'a');
  EXPECT_EQ(sha256_hex({reinterpret_cast<const std::uint8_t*>(two_blocks.data()), two_blocks.size()}),
            "41edece42d63e8d9bf515a9ba6932e1c20cbc9f5a5d134645adb5db1b9737ea3");
}

TEST(Models, TableNamesEveryModelOnce) {
  for (const char* key :
       {"superpoint", "xfeat", "lighterglue", "superglue_outdoor", "superglue_indoor", "superpoint_lightglue"}) {
    EXPECT_EQ(model_spec(key).key, key);
    EXPECT_FALSE(model_spec(key).source.empty());
  }
  EXPECT_EQ(model_spec("xfeat").file, "xfeat/xfeat_480x640.onnx");
  EXPECT_THROW((void)model_spec("sift"), Error);
  // The Apache-2.0 models ship with hylivo; the others are fetched from their official URL.
  EXPECT_TRUE(model_spec("xfeat").ships_with_hylivo());
  EXPECT_TRUE(model_spec("lighterglue").ships_with_hylivo());
  EXPECT_EQ(model_spec("superglue_outdoor").download_name(), "superglue_outdoor.pth");
  EXPECT_EQ(model_spec("superpoint_lightglue").url,
            "https://github.com/cvg/LightGlue/releases/download/v0.1_arxiv/superpoint_lightglue.pth");
  EXPECT_EQ(model_fetch_command(model_spec("superglue_outdoor")), "hylivo models fetch superglue_outdoor");
}

TEST(Models, ShippedModelsAreInTheRepositoryWithTheirChecksums) {
  // models/README.md states these sha256 (the files of ../shared/models they were copied from).
  EXPECT_EQ(sha256_file(repository_models() / "xfeat/xfeat_480x640.onnx"),
            "25848f5ed0af900468bfa949eb410269bc4738f04d1c014521df4dba160ee3cc");
  EXPECT_EQ(sha256_file(repository_models() / "lighterglue/lighterglue_L3.safetensors"),
            "d775ba2f868f74a7fb0cc3c0972018ca77173382c51e2c608cf58163f4faa430");
  EXPECT_TRUE(std::filesystem::is_regular_file(repository_models() / "LICENSE-Apache-2.0"));
}

TEST(Models, ConfigDirectoryComesFirstThenEnvironmentThenUserCacheThenRepository) {
  const auto dir = fake_models_dir("config");
  FeaturesConfig config;
  config.model_dir = dir.string();
  ::setenv("HYLIVO_MODELS_DIR", "/nonexistent/env_models", 1);
  ::setenv("XDG_CACHE_HOME", "/nonexistent/xdg_cache", 1);
  const auto path = model_search_path(config);
  ASSERT_GE(path.size(), 4U);
  EXPECT_EQ(path[0], dir);
  EXPECT_EQ(path[1], std::filesystem::path("/nonexistent/env_models"));
  EXPECT_EQ(path[2], std::filesystem::path("/nonexistent/xdg_cache/hylivo/models"));
  EXPECT_EQ(path[3], std::filesystem::path(HYLIVO_SOURCE_DIR) / "models");
  // The team's ../shared/models only where it exists (a user's clone has none).
  const auto shared = (std::filesystem::path(HYLIVO_SOURCE_DIR) / ".." / "shared" / "models").lexically_normal();
  EXPECT_EQ(path.size(), std::filesystem::is_directory(shared) ? 5U : 4U);
  ::unsetenv("XDG_CACHE_HOME");
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home != '\0') {
    EXPECT_EQ(user_model_cache(), std::filesystem::path(home) / ".cache/hylivo/models");
  }
  EXPECT_EQ(find_model("superglue_outdoor", config), dir / "superglue/superglue_outdoor.safetensors");
  ::setenv("HYLIVO_MODELS_DIR", dir.string().c_str(), 1);
  EXPECT_EQ(find_model("superglue_outdoor", FeaturesConfig{}), dir / "superglue/superglue_outdoor.safetensors");
  ::unsetenv("HYLIVO_MODELS_DIR");
  const ModelStatus status = model_status(model_spec("superglue_outdoor"), config, true);
  ASSERT_TRUE(status.path.has_value());
  EXPECT_EQ(status.size, 3U);
  EXPECT_EQ(status.sha256, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

TEST(Models, MissingModelFailsFastWithFileSourceAndFix) {
  FeaturesConfig config;
  config.model_dir = "/nonexistent/models";
  ::setenv("HYLIVO_MODELS_DIR", "/nonexistent/env_models", 1);
  if (find_model("superpoint_lightglue", config)) GTEST_SKIP() << "weights installed in the default path";
  try {
    (void)require_model("superpoint_lightglue", config);
    FAIL() << "expected kModelMissing";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kModelMissing);
    const std::string msg = e.what();
    EXPECT_NE(msg.find("lightglue/superpoint_lightglue.safetensors"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/nonexistent/models"), std::string::npos) << msg;
    EXPECT_NE(msg.find("cvg/LightGlue"), std::string::npos) << msg;
    EXPECT_NE(msg.find("HYLIVO_MODELS_DIR"), std::string::npos) << msg;
    EXPECT_NE(msg.find("get it with: hylivo models fetch superpoint_lightglue"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line";
  }
  ::unsetenv("HYLIVO_MODELS_DIR");
}

TEST(Models, UnreadableWeightsFailInTheFactory) {
  const auto dir = fake_models_dir("corrupt");
  std::filesystem::create_directories(dir / "xfeat");
  std::ofstream(dir / "xfeat/xfeat_480x640.onnx") << "not an onnx file";
  FeaturesConfig config;
  config.model_dir = dir.string();
  try {
    (void)make_extractor("xfeat", config);
    FAIL() << "expected kModelMissing";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kModelMissing) << e.what();
  }
}

}  // namespace
}  // namespace hylivo::features
