#include "config/strict_yaml.h"

#include <gtest/gtest.h>

namespace stride::config {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(StrictYaml, ReadsRequiredAndOptionalKeys) {
  const StrictMap m(LoadYamlString("a: 1.5\nb: hello\nv: [1, 2, 3]\n", "t.yaml"), "t.yaml", "");
  EXPECT_DOUBLE_EQ(m.Required<double>("a"), 1.5);
  EXPECT_EQ(m.Required<std::string>("b"), "hello");
  EXPECT_EQ(m.Optional<int>("c", 7), 7);
  EXPECT_EQ(m.RequiredVector("v", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_NO_THROW(m.Finish());
}

TEST(StrictYaml, UnknownKeyNamesFileLineAndKey) {
  const StrictMap m(LoadYamlString("alpha: 1\nbetta: 2\n", "cfg.yaml"), "cfg.yaml", "section");
  m.Required<int>("alpha");
  const std::string error = ErrorOf([&] { m.Finish(); });
  EXPECT_NE(error.find("cfg.yaml:2:1"), std::string::npos) << error;
  EXPECT_NE(error.find("unknown key 'betta'"), std::string::npos) << error;
  EXPECT_NE(error.find("alpha"), std::string::npos) << error;  // lists the known keys
}

TEST(StrictYaml, MissingKeyIsAnError) {
  const StrictMap m(LoadYamlString("outer:\n  x: 1\n", "cfg.yaml"), "cfg.yaml", "");
  const StrictMap outer = m.Map("outer");
  const std::string error = ErrorOf([&] { outer.Required<double>("y"); });
  EXPECT_NE(error.find("missing required key 'outer.y'"), std::string::npos) << error;
  EXPECT_NE(error.find("cfg.yaml:2"), std::string::npos) << error;
}

TEST(StrictYaml, WrongTypeNamesTheValue) {
  const StrictMap m(LoadYamlString("rate: fast\n", "cfg.yaml"), "cfg.yaml", "");
  const std::string error = ErrorOf([&] { m.Required<double>("rate"); });
  EXPECT_NE(error.find("cfg.yaml:1:7"), std::string::npos) << error;
  EXPECT_NE(error.find("'fast'"), std::string::npos) << error;
}

TEST(StrictYaml, SyntaxErrorHasLine) {
  const std::string error = ErrorOf([] { LoadYamlString("a: [1, 2\nb: 3\n", "bad.yaml"); });
  EXPECT_NE(error.find("bad.yaml:"), std::string::npos) << error;
  EXPECT_NE(error.find("syntax error"), std::string::npos) << error;
}

TEST(StrictYaml, WrongVectorLength) {
  const StrictMap m(LoadYamlString("v: [1, 2]\n", "cfg.yaml"), "cfg.yaml", "");
  EXPECT_NE(ErrorOf([&] { m.RequiredVector("v", 3); }).find("list of 3 numbers"), std::string::npos);
}

}  // namespace
}  // namespace stride::config
