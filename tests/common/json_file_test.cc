// DumpJson prints what nlohmann reads back (keys in insertion order, non-finite numbers
// as null, escapes, bytes that are not UTF-8); ReadJsonFile names the file it cannot
// read; WriteFileAtomically leaves either the whole file or nothing.
#include "common/json_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "test_support/test_paths.h"

namespace stride::common {
namespace {

using nlohmann::ordered_json;

TEST(DumpJson, KeysKeepInsertionOrderAndNestedValuesReadBack) {
  ordered_json j;
  j["zeta"] = 1;
  j["alpha"] = std::uint64_t{18446744073709551615u};
  j["mid"] = ordered_json{{"b", true}, {"a", -2}};
  j["rows"] = ordered_json::array({ordered_json{{"name", "x"}, {"value", 1.5}}});
  j["empty"] = ordered_json::array();
  j["last"] = false;
  const std::string text = DumpJson(j);
  EXPECT_LT(text.find("\"zeta\""), text.find("\"alpha\""));
  EXPECT_LT(text.find("\"alpha\""), text.find("\"mid\""));
  EXPECT_LT(text.find("\"b\""), text.find("\"a\""));
  EXPECT_LT(text.find("\"mid\""), text.find("\"last\""));
  EXPECT_EQ(text.substr(0, 13), "{\n  \"zeta\": 1");  // two-space indentation
  EXPECT_EQ(text.back(), '\n');

  const nlohmann::json n = nlohmann::json::parse(text);
  EXPECT_EQ(n["zeta"].get<int>(), 1);
  EXPECT_EQ(n["alpha"].get<std::uint64_t>(), 18446744073709551615u);
  EXPECT_TRUE(n["mid"]["b"].get<bool>());
  EXPECT_EQ(n["mid"]["a"].get<int>(), -2);
  ASSERT_TRUE(n["rows"].is_array());
  EXPECT_DOUBLE_EQ(n["rows"][0]["value"].get<double>(), 1.5);
  EXPECT_TRUE(n["empty"].is_array());
  EXPECT_TRUE(n["empty"].empty());
  EXPECT_FALSE(n["last"].get<bool>());
}

TEST(DumpJson, NonFiniteNumbersAreNull) {
  ordered_json j;
  j["nan"] = std::nan("");
  j["inf"] = std::numeric_limits<double>::infinity();
  j["minus_inf"] = -std::numeric_limits<double>::infinity();
  j["finite"] = 0.1;
  const std::string text = DumpJson(j);
  EXPECT_NE(text.find("\"nan\": null,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"inf\": null,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"minus_inf\": null,"), std::string::npos) << text;
  const nlohmann::json n = nlohmann::json::parse(text);
  EXPECT_TRUE(n["nan"].is_null());
  EXPECT_TRUE(n["inf"].is_null());
  EXPECT_TRUE(n["minus_inf"].is_null());
  EXPECT_EQ(n["finite"].get<double>(), 0.1);  // shortest text that reads back exactly
  EXPECT_NE(text.find("\"finite\": 0.1\n"), std::string::npos) << text;
}

TEST(DumpJson, EscapesQuotesControlCharactersAndBadBytes) {
  ordered_json j;
  j["quoted \"key\""] = "a \"quoted\"\tname\\";
  j["line"] = "line\nbreak\x01";
  j["bytes"] = std::string("bad \xff byte");
  const std::string text = DumpJson(j);
  EXPECT_NE(text.find(R"("a \"quoted\"\tname\\")"), std::string::npos) << text;
  EXPECT_NE(text.find(R"("line\nbreak\u0001")"), std::string::npos) << text;
  const nlohmann::json n = nlohmann::json::parse(text);
  EXPECT_EQ(n["quoted \"key\""].get<std::string>(), "a \"quoted\"\tname\\");
  EXPECT_EQ(n["line"].get<std::string>(), "line\nbreak\x01");
  EXPECT_EQ(n["bytes"].get<std::string>(), "bad \xef\xbf\xbd byte");  // U+FFFD
}

TEST(ReadJsonFile, ReadsAFileAndNamesTheOneItCannotRead) {
  const std::string dir = testing::ScratchDir();
  WriteFileAtomically(dir + "/report.json", "{\"a\": [1, 2.5, null]}\n");
  const nlohmann::json n = ReadJsonFile(dir + "/report.json");
  EXPECT_EQ(n["a"][1].get<double>(), 2.5);
  EXPECT_TRUE(n["a"][2].is_null());
  WriteFileAtomically(dir + "/broken.json", "{\"a\": ");
  for (const std::string name : {"broken.json", "missing.json"}) {
    try {
      ReadJsonFile(dir + "/" + name);
      FAIL() << "expected an error for " << name;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(WriteFileAtomically, WritesTheWholeFileAndLeavesNoPartial) {
  const std::string dir = testing::ScratchDir();
  WriteFileAtomically(dir + "/report.json", "{\"a\": 1}\n");
  WriteFileAtomically(dir + "/report.json", "{\"a\": 2}\n");  // replaces
  EXPECT_EQ(testing::ReadFile(dir + "/report.json"), "{\"a\": 2}\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/report.json.partial"));
  try {
    WriteFileAtomically(dir + "/no/such/folder/report.json", "x");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/folder/report.json"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/no"));
}

}  // namespace
}  // namespace stride::common
