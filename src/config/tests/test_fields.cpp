#include <gtest/gtest.h>

#include <hylivo/common/calibration.hpp>
#include <hylivo/config/fields.hpp>

namespace hylivo::config {
namespace {

enum class Mode { kFast, kSlow };
constexpr auto enum_names(Mode) { return std::array{std::pair{Mode::kFast, "fast"}, std::pair{Mode::kSlow, "slow"}}; }

struct Inner {
  int count = 3;
  std::vector<double> values{1.0, 2.0};
};
template <class V>
void fields(V& v, Inner& c) {
  v("count", c.count, "a count");
  v("values", c.values, "some values");
}

struct Outer {
  double voxel_size = 0.5;
  Mode mode = Mode::kFast;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  Inner inner;
  std::string name = "x";
  bool flag = false;
};
template <class V>
void fields(V& v, Outer& c) {
  v("voxel_size", c.voxel_size, "edge");
  v("mode", c.mode, "mode");
  v("T", c.T, "transform");
  v("inner", c.inner, "");
  v("name", c.name, "");
  v("flag", c.flag, "");
}

std::string error_of(const std::string& yaml) {
  try {
    (void)read_yaml<Outer>(YAML::Load(yaml));
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kConfig);
    return e.what();
  }
  return "";
}

TEST(Config, DefaultsAndOverrides) {
  const auto c = read_yaml<Outer>(YAML::Load("voxel_size: 2.0\nmode: slow\ninner: {count: 7}\nflag: true"));
  EXPECT_DOUBLE_EQ(c.voxel_size, 2.0);
  EXPECT_EQ(c.mode, Mode::kSlow);
  EXPECT_EQ(c.inner.count, 7);
  EXPECT_EQ(c.inner.values.size(), 2U);
  EXPECT_TRUE(c.flag);
  EXPECT_EQ(c.name, "x");
}

TEST(Config, MatrixFlatOrRows) {
  const auto a = read_yaml<Outer>(YAML::Load("T: [1,0,0,5, 0,1,0,6, 0,0,1,7, 0,0,0,1]"));
  const auto b = read_yaml<Outer>(YAML::Load("T: [[1,0,0,5],[0,1,0,6],[0,0,1,7],[0,0,0,1]]"));
  EXPECT_DOUBLE_EQ(a.T(0, 3), 5.0);
  EXPECT_DOUBLE_EQ(a.T(2, 3), 7.0);
  EXPECT_TRUE(a.T.isApprox(b.T));
  EXPECT_NE(error_of("T: [1, 2, 3]").find("needs 4x4 = 16 numbers"), std::string::npos);
}

TEST(Config, UnknownKeyNamesClosest) {
  const std::string msg = error_of("inner: {cuont: 4}");
  EXPECT_NE(msg.find("unknown key 'inner.cuont'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'count'"), std::string::npos) << msg;
}

TEST(Config, BadEnumAndType) {
  EXPECT_NE(error_of("mode: slwo").find("did you mean 'slow'"), std::string::npos);
  EXPECT_NE(error_of("voxel_size: abc").find("must be a number"), std::string::npos);
  EXPECT_NE(error_of("inner: 3").find("must be a mapping"), std::string::npos);
}

TEST(Config, WriteThenReadIsIdentity) {
  Outer c;
  c.voxel_size = 0.25;
  c.mode = Mode::kSlow;
  c.T(1, 3) = -3.5;
  c.inner.values = {4.0};
  const std::string text = to_yaml(c);
  const auto back = read_yaml<Outer>(YAML::Load(text));
  EXPECT_DOUBLE_EQ(back.voxel_size, 0.25);
  EXPECT_EQ(back.mode, Mode::kSlow);
  EXPECT_DOUBLE_EQ(back.T(1, 3), -3.5);
  EXPECT_EQ(back.inner.values, std::vector<double>{4.0});
}

TEST(Config, Overrides) {
  YAML::Node root = YAML::Load("inner: {count: 1}");
  apply_override(root, "inner.count=9");
  apply_override(root, "mode=slow");
  const auto c = read_yaml<Outer>(root);
  EXPECT_EQ(c.inner.count, 9);
  EXPECT_EQ(c.mode, Mode::kSlow);
}

TEST(Config, SensorConfigRoundTrip) {
  SensorConfig s;
  s.imu.accel_unit = AccelUnit::kG;
  s.camera.distortion = {0.1, -0.2, 0.0, 0.0};
  const auto back = read_yaml<SensorConfig>(YAML::Load(to_yaml(s)));
  EXPECT_EQ(back.imu.accel_unit, AccelUnit::kG);
  EXPECT_EQ(back.camera.distortion.size(), 4U);
}

}  // namespace
}  // namespace hylivo::config

namespace hylivo::config {
namespace {
TEST(Config, EnumNameRoundTrip) {
  EXPECT_EQ(enum_name(AccelUnit::kG), "g");
  EXPECT_EQ(enum_from_name<AccelUnit>("m/s2", "unit"), AccelUnit::kMetersPerSecond2);
  EXPECT_THROW((void)enum_from_name<AccelUnit>("furlongs", "unit"), Error);
}
}  // namespace
}  // namespace hylivo::config
