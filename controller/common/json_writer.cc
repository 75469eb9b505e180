#include "common/json_writer.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace stride::common {

std::string JsonEscape(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::Add(const std::string& key, double value) {
  if (!std::isfinite(value)) {
    entries_.emplace_back(key, "null");
  } else {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.9g", value);
    entries_.emplace_back(key, buf);
  }
  return *this;
}

JsonObject& JsonObject::Add(const std::string& key, long long value) {
  entries_.emplace_back(key, std::to_string(value));
  return *this;
}

JsonObject& JsonObject::Add(const std::string& key, bool value) {
  entries_.emplace_back(key, value ? "true" : "false");
  return *this;
}

JsonObject& JsonObject::Add(const std::string& key, const std::string& value) {
  entries_.emplace_back(key, JsonEscape(value));
  return *this;
}

JsonObject& JsonObject::Add(const std::string& key, const JsonObject& value) {
  nested_.push_back(value);
  entries_.emplace_back(key, "\x01" + std::to_string(nested_.size() - 1));
  return *this;
}

JsonObject& JsonObject::Add(const std::string& key, const std::vector<JsonObject>& array) {
  arrays_.push_back(array);
  entries_.emplace_back(key, "\x02" + std::to_string(arrays_.size() - 1));
  return *this;
}

std::string JsonObject::Dump(int indent) const {
  const std::string pad(indent + 2, ' ');
  std::string out = "{\n";
  for (size_t i = 0; i < entries_.size(); ++i) {
    const auto& [key, value] = entries_[i];
    out += pad + JsonEscape(key) + ": ";
    if (!value.empty() && value[0] == '\x01') {
      out += nested_[std::stoul(value.substr(1))].Dump(indent + 2);
    } else if (!value.empty() && value[0] == '\x02') {
      const auto& array = arrays_[std::stoul(value.substr(1))];
      out += "[";
      for (size_t k = 0; k < array.size(); ++k) {
        out += (k ? ",\n" : "\n") + pad + "  " + array[k].Dump(indent + 4);
      }
      out += array.empty() ? "]" : "\n" + pad + "]";
    } else {
      out += value;
    }
    out += (i + 1 < entries_.size()) ? ",\n" : "\n";
  }
  return out + std::string(indent, ' ') + "}";
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  const std::string temp = path + ".partial";
  {
    std::ofstream out(temp);
    out << content;
    if (!out) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(temp, path);
}

}  // namespace stride::common
