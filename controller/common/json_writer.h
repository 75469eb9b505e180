// A small writer for flat-or-nested JSON reports (metrics.json, summaries). Keys
// keep insertion order; numbers print with %.9g (non-finite values as null).
// WriteFileAtomically writes `<path>.partial` and renames it, so a report is either
// complete or absent. Not for the real-time path.
#pragma once

#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace stride::common {

class JsonObject {
 public:
  JsonObject& Add(const std::string& key, double value);
  JsonObject& Add(const std::string& key, long long value);
  template <typename T>
    requires(std::is_integral_v<T> && !std::is_same_v<T, bool> && !std::is_same_v<T, long long>)
  JsonObject& Add(const std::string& key, T value) {
    return Add(key, static_cast<long long>(value));
  }
  JsonObject& Add(const std::string& key, bool value);
  JsonObject& Add(const std::string& key, const std::string& value);
  JsonObject& Add(const std::string& key, const char* value) { return Add(key, std::string(value)); }
  JsonObject& Add(const std::string& key, const JsonObject& value);
  // An array of objects (e.g. the rows of a table).
  JsonObject& Add(const std::string& key, const std::vector<JsonObject>& array);

  std::string Dump(int indent = 0) const;

 private:
  // key and encoded value; a nested object is "\x01<index into nested_>", an array
  // "\x02<index into arrays_>"
  std::vector<std::pair<std::string, std::string>> entries_;
  std::vector<JsonObject> nested_;
  std::vector<std::vector<JsonObject>> arrays_;
};

std::string JsonEscape(const std::string& text);

// Throws std::runtime_error naming the path on failure.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace stride::common
