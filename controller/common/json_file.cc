#include "common/json_file.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace stride::common {

std::string DumpJson(const nlohmann::ordered_json& j) {
  return j.dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path + ": not JSON: " + e.what());
  }
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string temp = path + ".partial";
  {
    std::ofstream out(temp);
    out << content;
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  std::error_code error;
  std::filesystem::rename(temp, path, error);
  if (error) throw std::runtime_error(path + ": cannot rename " + temp + ": " + error.message());
}

}  // namespace stride::common
