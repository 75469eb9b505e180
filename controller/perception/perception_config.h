// Strict YAML loading of the perception configs (defaults in config/perception/).
// Every field of the struct is a required key: a missing, unknown or mistyped key, or a
// value that fails validation, is a config::ConfigError naming file, line and key.
// Not real-time safe.
#pragma once

#include <string>

#include "config/strict_yaml.h"
#include "perception/elevation_map.h"
#include "perception/map_drift_correction.h"
#include "perception/map_processing.h"

namespace stride::perception {

// Reads a mapping with exactly the fields of ElevationMapConfig (calls Finish()).
ElevationMapConfig ReadElevationMapConfig(const config::StrictMap& map);
// Reads a mapping with exactly the fields of MapProcessingConfig (calls Finish()).
MapProcessingConfig ReadMapProcessingConfig(const config::StrictMap& map);
// Reads a mapping with exactly the fields of MapDriftCorrectionConfig (calls Finish()).
MapDriftCorrectionConfig ReadMapDriftCorrectionConfig(const config::StrictMap& map);

// A file whose root has the keys `elevation_map`, `map_processing` and
// `map_drift_correction`.
struct PerceptionConfig {
  ElevationMapConfig elevation_map;
  MapProcessingConfig map_processing;
  MapDriftCorrectionConfig map_drift_correction;
};
PerceptionConfig LoadPerceptionConfigFile(const std::string& path);
PerceptionConfig LoadPerceptionConfigString(const std::string& yaml, const std::string& name);

}  // namespace stride::perception
