// The CSV reader of the run logs: cells by column name, empty last cells, and errors
// that name the file and the line.
#include "sim/csv_reader.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "test_support/test_paths.h"

namespace stride::sim {
namespace {

std::string Write(const std::string& text) {
  const std::string path = testing::ScratchDir() + "/log.csv";
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text) {
  try {
    CsvReader csv;
    csv.Open(Write(text));
    while (csv.Next()) csv.Number("b");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(CsvReader, ReadsCellsByColumnName) {
  CsvReader csv;
  ASSERT_TRUE(csv.Open(Write("a,b,c\n1.5,x,\n\n-2,nan,7\n")));
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Number("a"), 1.5);
  EXPECT_EQ(csv.Text("b"), "x");
  EXPECT_EQ(csv.Text("c"), "");  // an empty last cell
  EXPECT_TRUE(csv.Has("c"));
  EXPECT_FALSE(csv.Has("d"));
  ASSERT_TRUE(csv.Next());  // the empty line is skipped
  EXPECT_EQ(csv.Number("a"), -2.0);
  EXPECT_TRUE(std::isnan(csv.Number("b")));
  EXPECT_FALSE(csv.Next());
}

TEST(CsvReader, MissingFileIsNoErrorButBadContentIs) {
  CsvReader csv;
  EXPECT_FALSE(csv.Open(testing::ScratchDir() + "/none.csv"));
  const std::string not_a_number = ErrorOf("a,b\n1,2\n3,x4\n");
  EXPECT_NE(not_a_number.find("log.csv:3: 'b' is not a number: 'x4'"), std::string::npos) << not_a_number;
  const std::string short_row = ErrorOf("a,b\n1\n");
  EXPECT_NE(short_row.find("log.csv:2: has 1 cells, the header 2"), std::string::npos) << short_row;
  EXPECT_NE(ErrorOf("a,c\n1,2\n").find("log.csv:2: no column 'b'"), std::string::npos);
  EXPECT_NE(ErrorOf("").find("log.csv:1: no header line"), std::string::npos);
}

}  // namespace
}  // namespace stride::sim
