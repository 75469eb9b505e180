#include "sim/csv_reader.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace stride::sim {
namespace {

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream s(line);
  std::string cell;
  while (std::getline(s, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();  // an empty last cell
  return out;
}

}  // namespace

bool CsvReader::Open(const std::string& path) {
  path_ = path;
  in_.open(path);
  if (!in_) return false;
  std::string header;
  if (!std::getline(in_, header)) Fail("no header line");
  const std::vector<std::string> names = Split(header);
  for (size_t i = 0; i < names.size(); ++i) column_[names[i]] = i;
  return true;
}

bool CsvReader::Next() {
  std::string line;
  while (std::getline(in_, line)) {
    ++line_;
    if (line.empty()) continue;
    cells_ = Split(line);
    if (cells_.size() != column_.size()) {
      Fail("has " + std::to_string(cells_.size()) + " cells, the header " + std::to_string(column_.size()));
    }
    return true;
  }
  return false;
}

const std::string& CsvReader::Text(const std::string& column) const {
  const auto it = column_.find(column);
  if (it == column_.end()) Fail("no column '" + column + "'");
  return cells_.at(it->second);
}

double CsvReader::Number(const std::string& column) const {
  const std::string& text = Text(column);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE) Fail("'" + column + "' is not a number: '" + text + "'");
  return v;
}

void CsvReader::Fail(const std::string& what) const {
  throw std::runtime_error(path_ + ":" + std::to_string(line_) + ": " + what);
}

}  // namespace stride::sim
