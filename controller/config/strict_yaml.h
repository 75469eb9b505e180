// Strict YAML configuration reading.
//
// Every config struct in stride is read through StrictMap: a key that the reader
// does not consume is an error, a required key that is missing is an error, and a
// value of the wrong type is an error. Each error names the file, the line and
// column (1-based) and the dotted key path, e.g.
//   scenarios/stand.yaml:12:3: unknown key 'duraton' in 'scenario' (known: duration, seed)
// Loading rejects what yaml-cpp would accept silently: a key given twice in one mapping
// (both lines named), a key that is not a plain scalar (`? [a, b]: 1`), a second
// document in the file; any yaml-cpp exception becomes a located ConfigError.
// Every number is finite (Required<double> and RequiredVector reject .nan and .inf);
// the range readers (RequiredNumber, RequiredInt, RequiredArray, RequiredEigen) also
// check a stated range and name it in the error:
//   config/controller/default.yaml:17:17: 'safety.max_tilt_rad' = nan must be in (0, 1.5708]
// Not real-time safe: configuration happens before the control loop starts.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace stride::config {

// Thrown for every configuration problem; what() is the full, user-facing message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Parses a YAML file; a parse error becomes a ConfigError with file:line:col.
YAML::Node LoadYamlFile(const std::string& path);
// Parses YAML text; `source_name` is used in messages instead of a file name.
YAML::Node LoadYamlString(const std::string& text, const std::string& source_name);

// "file:line:col" for a node (1-based), or just "file" when the node has no mark.
std::string Where(const std::string& file, const YAML::Node& node);

// An interval of allowed values; every Range also requires a finite number.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;  // lo itself excluded
  bool hi_open = true;  // hi itself excluded

  bool Contains(double value) const;
  // "(0, 1.5708]", "> 0", ">= 0", "finite"
  std::string ToString() const;
};
inline Range Finite() { return {}; }
inline Range Positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
inline Range NonNegative() { return {0.0, std::numeric_limits<double>::infinity(), false, true}; }
inline Range Closed(double lo, double hi) { return {lo, hi, false, false}; }     // [lo, hi]
inline Range Open(double lo, double hi) { return {lo, hi, true, true}; }         // (lo, hi)
inline Range OpenClosed(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
inline Range ClosedOpen(double lo, double hi) { return {lo, hi, false, true}; }  // [lo, hi)

// A YAML mapping read strictly. Call Finish() after reading all keys (or let
// the owner do it): keys that were never read are reported as unknown.
class StrictMap {
 public:
  StrictMap(YAML::Node node, std::string file, std::string path);

  bool Has(const std::string& key) const;

  // Value of a key that must be present (a floating-point value must be finite).
  template <typename T>
  T Required(const std::string& key) const;
  // Value of a key that may be absent (documented default).
  template <typename T>
  T Optional(const std::string& key, const T& fallback) const;
  // A number that must be present and lie in `range`.
  double RequiredNumber(const std::string& key, const Range& range) const;
  // The same for a key that may be absent.
  double OptionalNumber(const std::string& key, double fallback, const Range& range) const;
  // An integer in [lo, hi].
  int RequiredInt(const std::string& key, int lo, int hi) const;
  int OptionalInt(const std::string& key, int fallback, int lo, int hi) const;
  // Fixed-length list of finite numbers, each in `range`, e.g. a 3-vector.
  std::vector<double> RequiredVector(const std::string& key, size_t size, const Range& range = Finite()) const;
  // The same into a std::array.
  template <size_t N>
  std::array<double, N> RequiredArray(const std::string& key, const Range& range = Finite()) const {
    const std::vector<double> v = RequiredVector(key, N, range);
    std::array<double, N> out{};
    std::copy(v.begin(), v.end(), out.begin());
    return out;
  }
  // The same into a fixed-size Eigen vector.
  template <int N>
  Eigen::Matrix<double, N, 1> RequiredEigen(const std::string& key, const Range& range = Finite()) const {
    const std::vector<double> v = RequiredVector(key, N, range);
    return Eigen::Matrix<double, N, 1>(v.data());
  }
  // A nested mapping (must be present and be a map).
  StrictMap Map(const std::string& key) const;
  // A nested sequence (must be present and be a sequence); entries read by the caller.
  YAML::Node Sequence(const std::string& key) const;
  // The raw node for keys whose value is free-form; marks the key as read.
  YAML::Node Raw(const std::string& key) const;

  // Records an optional key that is absent, so error messages list it as known.
  void Allow(const std::string& key) const { read_.insert(key); }

  // Throws ConfigError listing the first unknown key (with its line) and all known keys.
  void Finish() const;

  // Runs a config validator (which throws std::invalid_argument naming the field) and
  // turns its complaint into a ConfigError located at this map.
  template <typename Validator>
  void CheckValid(Validator&& validate) const {
    try {
      validate();
    } catch (const std::invalid_argument& e) {
      Fail("", e.what());
    }
  }

  // An error located at `key` (or at this map when `key` is empty).
  [[noreturn]] void Fail(const std::string& key, const std::string& message) const;
  // "'path.key' = value must be in <range>" located at `key`.
  [[noreturn]] void FailRange(const std::string& key, double value, const std::string& range) const;

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  // The dotted path of a key of this map, e.g. "safety.max_tilt_rad".
  std::string KeyPath(const std::string& key) const;

 private:
  // " (unrecognised keys here: a, b)" for keys not read so far, e.g. a misspelling
  std::string UnreadKeysHint() const;
  YAML::Node Find(const std::string& key) const;  // marks the key as read
  template <typename T>
  T ReadScalar(const std::string& key) const;  // present, a scalar, of type T

  YAML::Node node_;
  std::string file_;
  std::string path_;
  mutable std::set<std::string> read_;
};

// A sequence entry that is itself a map, as StrictMap (path "parent[i]").
StrictMap SequenceEntry(const YAML::Node& sequence, size_t index, const std::string& file,
                        const std::string& parent_path);

// A number formatted for messages ("nan", "inf", "0.8", "1e-07").
std::string FormatNumber(double value);

// implementation of the templates

template <typename T>
T StrictMap::ReadScalar(const std::string& key) const {
  const YAML::Node value = Find(key);
  if (!value) Fail("", "missing required key '" + KeyPath(key) + "'" + UnreadKeysHint());
  if (!value.IsScalar()) {
    throw ConfigError(Where(file_, value) + ": key '" + KeyPath(key) + "' must be a scalar");
  }
  try {
    return value.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(Where(file_, value) + ": key '" + KeyPath(key) + "' has value '" + value.Scalar() +
                      "' of the wrong type");
  }
}

template <typename T>
T StrictMap::Required(const std::string& key) const {
  const T out = ReadScalar<T>(key);
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(out)) FailRange(key, out, Finite().ToString());
  }
  return out;
}

template <typename T>
T StrictMap::Optional(const std::string& key, const T& fallback) const {
  if (!Has(key)) {
    read_.insert(key);
    return fallback;
  }
  return Required<T>(key);
}

}  // namespace stride::config
