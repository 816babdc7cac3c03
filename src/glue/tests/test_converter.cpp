// scripts/convert_checkpoint.py: its hand-written safetensors writer and the
// official-name renaming, read back by the strict reader (needs python3).
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include <hylivo/glue/weights_file.hpp>

namespace hylivo::glue {
namespace {

TEST(Converter, SelftestFileReadsBackWithOfficialNames) {
  if (std::system("python3 --version > /dev/null 2>&1") != 0) GTEST_SKIP() << "python3 not available";
  const std::filesystem::path out = std::filesystem::path(HYLIVO_BINARY_DIR) / "glue_converter_selftest.safetensors";
  const std::string command = std::string("python3 ") + HYLIVO_SOURCE_DIR + "/scripts/convert_checkpoint.py --selftest " +
                              out.string();
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const TensorMap map = load_tensor_map(out);
  ASSERT_TRUE(map.contains("transformers.0.self_attn.Wqkv.weight"));
  const MatrixRM w = map.matrix("transformers.0.self_attn.Wqkv.weight", 3);
  ASSERT_EQ(w.rows(), 2);
  EXPECT_FLOAT_EQ(w(1, 2), 2.5F);
  EXPECT_FLOAT_EQ(map.scalar("bin_score"), 1.25F);
  EXPECT_EQ(map.at("counts").values, (std::vector<float>{-1.F, 7.F}));
  std::filesystem::remove(out);
}

}  // namespace
}  // namespace hylivo::glue
