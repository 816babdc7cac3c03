#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <hylivo/common/error.hpp>
#include <hylivo/features/safetensors.hpp>

#include "reference.hpp"

namespace hylivo::features {
namespace {

std::vector<std::byte> file_of(const std::string& header, const std::vector<std::uint8_t>& data) {
  std::vector<std::byte> out(8 + header.size() + data.size());
  const std::uint64_t n = header.size();
  std::memcpy(out.data(), &n, 8);
  std::memcpy(out.data() + 8, header.data(), header.size());
  if (!data.empty()) std::memcpy(out.data() + 8 + header.size(), data.data(), data.size());
  return out;
}

std::vector<std::uint8_t> bytes_of(const void* p, std::size_t n) {
  const auto* b = static_cast<const std::uint8_t*>(p);
  return {b, b + n};
}

TEST(SafeTensors, ParsesAllDtypesScalarsAndMetadataInHeaderOrder) {
  const float f[3] = {1.5F, -2.F, 3.25F};
  const std::int32_t i32 = -7;
  const std::int64_t i64[2] = {1LL << 40, -3};
  std::vector<std::uint8_t> data = bytes_of(f, sizeof f);
  const auto b = bytes_of(&i32, 4);
  data.insert(data.end(), b.begin(), b.end());
  const auto c = bytes_of(i64, sizeof i64);  // at offset 16: not 8-aligned relative to header + data start
  data.insert(data.end(), c.begin(), c.end());
  const std::string header =
      R"({"__metadata__":{"note":"x"},"zeta":{"dtype":"F32","shape":[3],"data_offsets":[0,12]},)"
      R"("a.b/c:0":{"dtype":"I32","shape":[],"data_offsets":[12,16]},)"
      R"("m":{"dtype":"I64","shape":[2,1],"data_offsets":[16,32]}}  )";
  const SafeTensors st = SafeTensors::parse(file_of(header, data), "mem");
  ASSERT_EQ(st.names(), (std::vector<std::string>{"zeta", "a.b/c:0", "m"}));
  EXPECT_EQ(st.metadata().at("note"), "x");
  EXPECT_EQ(st.f32("zeta")[2], 3.25F);
  EXPECT_EQ(st.f32("zeta", {3}).size(), 3U);
  EXPECT_EQ(st.i32("a.b/c:0")[0], -7);
  EXPECT_TRUE(st.info("a.b/c:0").shape.empty());
  EXPECT_EQ(st.info("a.b/c:0").numel(), 1);
  EXPECT_EQ(st.i64("m")[0], 1LL << 40);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(st.i64("m").data()) % 8, 0U);
  EXPECT_THROW((void)st.f32("m"), Error);         // dtype mismatch
  EXPECT_THROW((void)st.f32("zeta", {1, 3}), Error);  // shape mismatch
  EXPECT_THROW((void)st.info("nope"), Error);
}

void expect_bad(const std::string& header, std::size_t data_bytes, ErrorCode code = ErrorCode::kBadData) {
  try {
    (void)SafeTensors::parse(file_of(header, std::vector<std::uint8_t>(data_bytes)), "mem");
    ADD_FAILURE() << "accepted: " << header;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
  }
}

TEST(SafeTensors, RejectsMalformedFiles) {
  expect_bad(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 12);  // trailing bytes
  expect_bad(R"({"t":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})", 4);   // truncated
  expect_bad(R"({"t":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", 8);   // size vs shape
  expect_bad(R"({"t":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})", 8);   // gap
  expect_bad(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
             12);  // overlap
  expect_bad(R"({"t":{"dtype":"F16","shape":[2],"data_offsets":[0,4]}})", 4, ErrorCode::kUnsupported);
  expect_bad(R"({"t":{"dtype":"F32","shape":[-1],"data_offsets":[0,4]}})", 4);
  expect_bad(R"({"t":{"dtype":"F32","shape":[1]}})", 4);
  expect_bad(R"([1,2])", 0);
  expect_bad(R"({"t":)", 0);
  std::vector<std::byte> huge_header(16);
  const std::uint64_t n = 1000;
  std::memcpy(huge_header.data(), &n, 8);
  EXPECT_THROW((void)SafeTensors::parse(huge_header, "mem"), Error);
  EXPECT_THROW((void)SafeTensors::parse(std::vector<std::byte>(3), "mem"), Error);
}

TEST(SafeTensors, MissingFileIsFileNotFound) {
  try {
    (void)SafeTensors::load("/nonexistent/x.safetensors");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kFileNotFound);
  }
}

TEST(SafeTensors, ReadsTheSharedReferenceTensors) {
  HYLIVO_REQUIRE_TESTDATA("superpoint/sparse.safetensors");
  const std::filesystem::path path = testing::testdata("superpoint/sparse.safetensors");
  const SafeTensors st = SafeTensors::load(path);
  EXPECT_EQ(st.info("keypoints1").shape, (std::vector<std::int64_t>{1073, 3}));
  EXPECT_EQ(st.info("matches").dtype, DType::kI64);
  EXPECT_EQ(st.i64("matches").size(), 82U);
}

}  // namespace
}  // namespace hylivo::features
