// JsonObject writes what a JSON reader reads back (yaml-cpp reads JSON), and
// WriteFileAtomically leaves either the whole file or nothing.
#include "common/json_writer.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "test_support/test_paths.h"

namespace stride::common {
namespace {

TEST(JsonObject, NestedObjectsArraysAndEscapesReadBack) {
  std::vector<JsonObject> rows;
  rows.push_back(JsonObject().Add("name", "a \"quoted\"\tname").Add("value", 1.5));
  rows.push_back(JsonObject().Add("name", "line\nbreak").Add("value", -2LL).Add("nested", JsonObject().Add("ok", true)));
  JsonObject j;
  j.Add("count", 2).Add("nan", std::nan("")).Add("rows", rows).Add("empty", std::vector<JsonObject>{}).Add("last", false);
  const YAML::Node n = YAML::Load(j.Dump());
  EXPECT_EQ(n["count"].as<int>(), 2);
  EXPECT_TRUE(n["nan"].IsNull());
  ASSERT_TRUE(n["rows"].IsSequence());
  ASSERT_EQ(n["rows"].size(), 2u);
  EXPECT_EQ(n["rows"][0]["name"].as<std::string>(), "a \"quoted\"\tname");
  EXPECT_DOUBLE_EQ(n["rows"][0]["value"].as<double>(), 1.5);
  EXPECT_EQ(n["rows"][1]["name"].as<std::string>(), "line\nbreak");
  EXPECT_EQ(n["rows"][1]["value"].as<int>(), -2);
  EXPECT_TRUE(n["rows"][1]["nested"]["ok"].as<bool>());
  ASSERT_TRUE(n["empty"].IsSequence());
  EXPECT_EQ(n["empty"].size(), 0u);
  EXPECT_FALSE(n["last"].as<bool>());
  // indented output reads back the same
  EXPECT_EQ(YAML::Load(j.Dump(4))["rows"][1]["nested"]["ok"].as<bool>(), true);
}

TEST(WriteFileAtomically, WritesTheWholeFileAndLeavesNoPartial) {
  const std::string dir = testing::ScratchDir();
  WriteFileAtomically(dir + "/report.json", "{\"a\": 1}\n");
  EXPECT_EQ(testing::ReadFile(dir + "/report.json"), "{\"a\": 1}\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.json.partial"));
  try {
    WriteFileAtomically(dir + "/no/such/folder/report.json", "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/folder/report.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace stride::common
