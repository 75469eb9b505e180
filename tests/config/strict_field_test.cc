// STRIDE_READ: the key read is the field's name, the field's type picks the reader, and
// the errors are StrictMap's (file:line:col, dotted key, the range).
#include "config/strict_field.h"

#include <gtest/gtest.h>

#include <string>

namespace stride::config {
namespace {

struct Fields {
  double gain = 0.0;
  int count = 0;
  bool enabled = false;
  Eigen::Vector2d weight = Eigen::Vector2d::Zero();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

void ReadAll(const StrictMap& m, Fields& c) {
  STRIDE_READ(m, c, gain, Positive());
  STRIDE_READ(m, c, count, 1, 4);
  STRIDE_READ(m, c, enabled);
  STRIDE_READ(m, c, weight, NonNegative());
  STRIDE_READ(m, c, offset);
  m.Finish();
}

TEST(StrictField, ReadsEachFieldFromTheKeyOfItsName) {
  const StrictMap m(
      LoadYamlString("gain: 2.5\ncount: 3\nenabled: true\nweight: [0.5, 1]\noffset: [-1, 0, 2]\n", "f.yaml"), "f.yaml",
      "part");
  Fields c;
  ReadAll(m, c);
  EXPECT_DOUBLE_EQ(c.gain, 2.5);
  EXPECT_EQ(c.count, 3);
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.weight, Eigen::Vector2d(0.5, 1.0));
  EXPECT_EQ(c.offset, Eigen::Vector3d(-1.0, 0.0, 2.0));
}

TEST(StrictField, ErrorsNameTheFileLineKeyAndRange) {
  // the message of the ConfigError that reading `yaml` throws ("" when it reads)
  const auto error = [](const std::string& yaml) {
    Fields c;
    try {
      ReadAll(StrictMap(LoadYamlString(yaml, "f.yaml"), "f.yaml", "part"), c);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string good_tail = "enabled: true\nweight: [0.5, 1]\noffset: [-1, 0, 2]\n";
  std::string e = error("gain: -1\ncount: 3\n" + good_tail);
  EXPECT_NE(e.find("f.yaml:1:7"), std::string::npos) << e;
  EXPECT_NE(e.find("'part.gain' = -1 must be > 0"), std::string::npos) << e;
  e = error("gain: 1\ncount: 5\n" + good_tail);
  EXPECT_NE(e.find("f.yaml:2:8"), std::string::npos) << e;
  EXPECT_NE(e.find("part.count"), std::string::npos) << e;
  e = error("gain: 1\ncount: 3\nenabled: true\nweight: [0.5, -1]\noffset: [-1, 0, 2]\n");
  EXPECT_NE(e.find("part.weight"), std::string::npos) << e;
  e = error("gain: 1\ncount: 3\nweight: [0.5, 1]\noffset: [-1, 0, 2]\n");
  EXPECT_NE(e.find("enabled"), std::string::npos) << e;  // missing
  e = error("gain: 1\ncount: 3\n" + good_tail + "gian: 2\n");
  EXPECT_NE(e.find("unknown key 'gian'"), std::string::npos) << e;
}

}  // namespace
}  // namespace stride::config
