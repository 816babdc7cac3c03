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
  for (const char* key : {"superpoint", "xfeat", "lighterglue", "superglue_outdoor", "superpoint_lightglue"}) {
    EXPECT_EQ(model_spec(key).key, key);
    EXPECT_FALSE(model_spec(key).source.empty());
  }
  EXPECT_EQ(model_spec("xfeat").file, "xfeat/xfeat_480x640.onnx");
  EXPECT_THROW((void)model_spec("sift"), Error);
}

TEST(Models, ConfigDirectoryComesFirstThenEnvironmentThenDefault) {
  const auto dir = fake_models_dir("config");
  FeaturesConfig config;
  config.model_dir = dir.string();
  ::setenv("HYLIVO_MODELS_DIR", "/nonexistent/env_models", 1);
  const auto path = model_search_path(config);
  ASSERT_EQ(path.size(), 3U);
  EXPECT_EQ(path[0], dir);
  EXPECT_EQ(path[1], std::filesystem::path("/nonexistent/env_models"));
  EXPECT_EQ(path[2].filename(), "models");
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
