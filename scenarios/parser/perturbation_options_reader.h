// Reads the scenario's `sim: perturbations:` section strictly (config/strict_yaml.h):
// every key optional, unknown keys, wrong types and numbers out of range are errors
// naming file:line and the key. `robot_model` is only checked to be a relative path
// here; the runner's preflight loads it (tools/runner/preflight.h). Not real-time safe.
#pragma once

#include "config/strict_yaml.h"
#include "scenarios/parser/perturbation_options.h"

namespace stride::scenario {

PerturbationOptions ReadPerturbationOptions(const config::StrictMap& perturbations);

}  // namespace stride::scenario
