// Batch files (tools/runner/batch_file.h): runs with paths relative to the file, read
// strictly.
#include "tools/runner/batch_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "config/strict_yaml.h"
#include "test_support/test_paths.h"

namespace stride::runner {
namespace {

std::string Write(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/batch.yaml";
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text) {
  try {
    LoadBatchFile(Write(testing::ScratchDir(), text));
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(BatchFile, RunsAreResolvedAgainstTheFilesFolder) {
  const std::string dir = testing::ScratchDir();
  const BatchFile b = LoadBatchFile(Write(dir,
                                          "description: two runs\n"
                                          "runs:\n"
                                          "  - {scenario: cases/a.yaml}\n"
                                          "  - {scenario: /abs/b.yaml, blind: true}\n"));
  EXPECT_EQ(b.description, "two runs");
  ASSERT_EQ(b.runs.size(), 2u);
  EXPECT_EQ(b.runs[0].scenario, dir + "/cases/a.yaml");
  EXPECT_FALSE(b.runs[0].blind);
  EXPECT_EQ(b.runs[1].scenario, "/abs/b.yaml");
  EXPECT_TRUE(b.runs[1].blind);
}

TEST(BatchFile, ErrorsNameTheFileLineAndKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"runs:\n  - {scenario: a.yaml, blnd: true}\n", "batch.yaml:2:"},
      {"runs:\n  - {scenario: a.yaml, blnd: true}\n", "unknown key 'blnd'"},
      {"runs:\n  - {blind: true}\n", "missing required key 'runs[0].scenario'"},
      {"runs:\n  - {scenario: a.yaml, blind: maybe}\n", "key 'runs[0].blind' has value 'maybe' of the wrong type"},
      {"runs: []\n", "batch.yaml:1:7: 'runs' must list at least one run"},
      {"description: no runs\n", "batch.yaml:1:1: missing required list 'runs'"},
      {"runs:\n  - {scenario: a.yaml}\nrnus: 1\n", "batch.yaml:3:1: unknown key 'rnus'"},
  };
  for (const auto& [text, expect] : cases) {
    const std::string error = ErrorOf(text);
    EXPECT_NE(error.find(expect), std::string::npos) << text << "\n" << error;
  }
}

}  // namespace
}  // namespace stride::runner
