// Reads a CSV file with a header line row by row, each cell by its column name (the
// run logs of stride-sim and stride-controller: comma-separated, no quoting). Errors
// throw std::runtime_error naming the file and line. Not real-time code.
#pragma once

#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace stride::sim {

class CsvReader {
 public:
  // False when the file cannot be opened; throws when it has no header line.
  bool Open(const std::string& path);
  // Moves to the next non-empty row; false at the end. Throws when the row has a
  // different number of cells than the header.
  bool Next();
  bool Has(const std::string& column) const { return column_.count(column) > 0; }
  // The cell of `column` in the current row; throws for an unknown column.
  const std::string& Text(const std::string& column) const;
  // The cell as a number (strtod: "nan" is a number); throws when it is not one.
  double Number(const std::string& column) const;
  [[noreturn]] void Fail(const std::string& what) const;

 private:
  std::string path_;
  std::ifstream in_;
  std::map<std::string, size_t> column_;
  std::vector<std::string> cells_;
  int line_ = 1;  // of the current row
};

}  // namespace stride::sim
