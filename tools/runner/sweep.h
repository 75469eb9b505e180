// Parameter sweeps (`stride sweep SWEEP.yaml`): one scenario run once per combination
// of parameter values (cartesian product, the first parameter varies slowest). A
// parameter is a key of a config file under config/, a dotted path through maps:
//
//   description: torso pitch scaling lambda (thesis Sec 4.1.2) on the trot
//   scenario: scenarios/trot_forward.yaml      # relative to the source root
//   parameters:
//     - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.0, 0.25, 0.5]}
//     - {file: config/motion/motion_optimizer.yaml, key: slacks.soft_penalty.lambda_quad,
//        values: [1.0e3, 1.0e4]}
//
// Each variant gets its own source root (<out>/variants/<id>/: models/ linked to the
// source tree, a copy of config/ with the variant's values written in), so the
// controller reads a variant exactly as it reads the shipped configuration: strictly.
// LoadSweep checks everything it can before anything runs (ConfigError with
// file:line:key): the sweep file's own keys, that each file exists under config/ and
// has the key, and that each value has the shipped value's shape (a scalar for a
// scalar, a list of the same length for a list). Value ranges are the controller's
// to check (`stride-controller --check-config`, run on every variant before the first
// run starts).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace stride::runner {

struct SweepParameter {
  std::string file;  // relative to the source root, e.g. config/motion/torso_control.yaml
  std::string key;   // dotted path, e.g. slacks.soft_penalty.lambda_quad
  std::vector<YAML::Node> values;
};

struct Sweep {
  std::string name;  // file stem
  std::string file;  // path it was read from
  std::string description;
  std::string scenario;  // path of the scenario, as given (relative to the source root)
  std::vector<SweepParameter> parameters;
};

// Throws config::ConfigError naming file:line:key for every problem.
Sweep LoadSweep(const std::string& path, const std::string& source_dir);

struct SweepVariant {
  std::string id;                                           // v00, v01, ...
  std::vector<std::pair<std::string, std::string>> labels;  // key -> value as YAML text
  std::vector<YAML::Node> values;                           // one per parameter
};

// The cartesian product of the parameter values, first parameter slowest.
std::vector<SweepVariant> ExpandSweep(const Sweep& sweep);

// Writes the variant's source root under `dir` and returns its path: `models` is a
// symlink to <source_dir>/models, config/ a copy with the variant's values set.
std::string WriteVariantRoot(const Sweep& sweep, const SweepVariant& variant, const std::string& source_dir,
                             const std::string& dir);

// The value as one line of YAML (flow style), e.g. "0.25" or "[1, 1, 100]".
std::string YamlText(const YAML::Node& value);

}  // namespace stride::runner
