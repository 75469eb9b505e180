// Reading a config struct's fields by name: the YAML key is the field's name, so the
// two cannot drift apart (one name per parameter). A thin layer over StrictMap:
//   STRIDE_READ(m, c, gain, config::Positive());  // c.gain = m.RequiredNumber("gain", ...)
//   STRIDE_READ(m, c, min_feet, 1, 4);             // an int: RequiredInt("min_feet", 1, 4)
//   STRIDE_READ(m, c, enabled);                    // a bool: Required<bool>("enabled")
//   STRIDE_READ(m, c, weight, config::NonNegative());  // Eigen::Vector<N>: RequiredEigen<N>
// The field's type picks the reader; a double needs a Range, an int its bounds, so a
// number is never read unchecked (no overload matches otherwise). Errors are StrictMap's
// (file:line:col and the dotted key). Not real-time safe: configuration only.
#pragma once

#include <Eigen/Core>
#include <string>

#include "config/strict_yaml.h"

namespace stride::config {

inline void ReadField(const StrictMap& m, const std::string& key, double& field, const Range& range) {
  field = m.RequiredNumber(key, range);
}
inline void ReadField(const StrictMap& m, const std::string& key, int& field, int lo, int hi) {
  field = m.RequiredInt(key, lo, hi);
}
inline void ReadField(const StrictMap& m, const std::string& key, bool& field) { field = m.Required<bool>(key); }
template <int N>
void ReadField(const StrictMap& m, const std::string& key, Eigen::Matrix<double, N, 1>& field,
               const Range& range = Finite()) {
  field = m.RequiredEigen<N>(key, range);
}

}  // namespace stride::config

// Reads key "field" of StrictMap `map` into `cfg.field` (see above).
#define STRIDE_READ(map, cfg, field, ...) \
  ::stride::config::ReadField((map), #field, (cfg).field __VA_OPT__(, ) __VA_ARGS__)
