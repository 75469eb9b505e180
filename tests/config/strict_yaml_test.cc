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

// a folder given as a file used to read as an empty document
TEST(StrictYaml, FolderIsNotAFile) {
  const std::string dir = ::testing::TempDir();
  const std::string error = ErrorOf([&] { LoadYamlFile(dir); });
  EXPECT_NE(error.find("is a folder, not a YAML file"), std::string::npos) << error;
  EXPECT_NE(ErrorOf([] { LoadYamlFile("/nonexistent/stride.yaml"); }).find("cannot open file"), std::string::npos);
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

TEST(StrictYaml, DuplicateKeyNamesBothLines) {
  const std::string error = ErrorOf([] { LoadYamlString("a: 1\nb:\n  c: 1\n  c: 2\n", "dup.yaml"); });
  EXPECT_NE(error.find("dup.yaml:4:3"), std::string::npos) << error;
  EXPECT_NE(error.find("duplicate key 'c'"), std::string::npos) << error;
  EXPECT_NE(error.find("line 3"), std::string::npos) << error;
}

TEST(StrictYaml, DuplicateKeyInsideAListEntry) {
  const std::string error = ErrorOf([] { LoadYamlString("l:\n  - {t: 1, t: 2}\n", "dup.yaml"); });
  EXPECT_NE(error.find("duplicate key 't'"), std::string::npos) << error;
}

TEST(StrictYaml, SecondDocumentIsAnError) {
  const std::string error = ErrorOf([] { LoadYamlString("a: 1\n---\na: 2\n", "two.yaml"); });
  EXPECT_NE(error.find("two.yaml:"), std::string::npos) << error;
  EXPECT_NE(error.find("second YAML document"), std::string::npos) << error;
}

// Found by tests/fuzz (scenario_fuzzer, corpus/scenario_fuzzer/timeout-stray-comma): yaml-cpp
// 0.7's LoadAll never returned on a ',' starting a document. A regression hangs this test
// until ctest's timeout.
TEST(StrictYaml, AStrayCommaIsASyntaxErrorNotAHang) {
  for (const char* text : {",\n", ", a: b\nx: 1\n", "\n\n  ,\n", ",,,"}) {
    const std::string error = ErrorOf([&] { LoadYamlString(text, "comma.yaml"); });
    EXPECT_NE(error.find("comma.yaml:"), std::string::npos) << error;
    EXPECT_NE(error.find("syntax error"), std::string::npos) << error;
  }
  // after a first document it is the second document that is reported
  const std::string error = ErrorOf([] { LoadYamlString("a: 1\n---\n,\n", "two.yaml"); });
  EXPECT_NE(error.find("two.yaml:2:1"), std::string::npos) << error;
  EXPECT_NE(error.find("second YAML document"), std::string::npos) << error;
}

TEST(StrictYaml, NonScalarKeyIsALocatedError) {
  const std::string error = ErrorOf([] { LoadYamlString("ok: 1\n? [a, b]\n: 1\n", "key.yaml"); });
  EXPECT_NE(error.find("key.yaml:2:3"), std::string::npos) << error;
  EXPECT_NE(error.find("plain name"), std::string::npos) << error;
}

TEST(StrictYaml, EveryYamlExceptionBecomesAConfigError) {
  for (const char* text : {"a: [1, 2\n", "a: b: c\n", "a: *undefined\n", "a: !<tag> {\n"}) {
    EXPECT_NE(ErrorOf([&] { LoadYamlString(text, "x.yaml"); }).find("x.yaml"), std::string::npos) << text;
  }
}

TEST(StrictYaml, NumbersMustBeFinite) {
  const StrictMap m(LoadYamlString("a: .nan\nb: .inf\nv: [1, -.inf]\n", "n.yaml"), "n.yaml", "s");
  EXPECT_NE(ErrorOf([&] { m.Required<double>("a"); }).find("n.yaml:1:4: 's.a' = nan must be finite"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.Required<double>("b"); }).find("'s.b' = inf"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.RequiredVector("v", 2); }).find("n.yaml:3:8: entry 1 of 's.v' = -inf"), std::string::npos);
}

TEST(StrictYaml, RangesAreNamedInTheError) {
  const StrictMap m(LoadYamlString("t: .nan\nk: -1\nr: 2.0\nn: 0\nv: [0.5, 1.5]\n", "r.yaml"), "r.yaml", "");
  EXPECT_NE(
      ErrorOf([&] { m.RequiredNumber("t", OpenClosed(0, 1.5)); }).find("r.yaml:1:4: 't' = nan must be in (0, 1.5]"),
      std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.RequiredNumber("k", Positive()); }).find("'k' = -1 must be > 0"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.RequiredNumber("r", Closed(0, 1)); }).find("must be in [0, 1]"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { m.RequiredInt("n", 1, 10); }).find("'n' = 0 must be in [1, 10]"), std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              m.RequiredEigen<2>("v", Closed(0, 1));
            }).find("r.yaml:5:10: entry 1 of 'v' = 1.5 must be in [0, 1]"),
            std::string::npos);
  EXPECT_DOUBLE_EQ(m.RequiredNumber("r", Positive()), 2.0);
  EXPECT_DOUBLE_EQ(m.RequiredNumber("k", Closed(-1, 0)), -1.0);
  EXPECT_TRUE(Open(0, 1).Contains(0.5));
  EXPECT_FALSE(Open(0, 1).Contains(0.0));
  EXPECT_TRUE(Closed(0, 1).Contains(1.0));
  EXPECT_FALSE(NonNegative().Contains(std::numeric_limits<double>::infinity()));
}

}  // namespace
}  // namespace stride::config
