// Checks of a scenario that need more than its own file, made before a run writes
// anything: `initial.keyframe` must be a keyframe of the robot model, and every walk
// entry of `commands` must use a gait of `locomotion.gaits` and stay within
// `locomotion.command_velocity_limits` of the scenario's controller config (the limits
// the controller would enforce at run time). Each problem is a config::ConfigError
// located in the scenario file (file:line:col and key): `stride run` exits 2.
// Then every configuration file the controller reads at start is loaded as
// `stride-controller --check-config` loads it (a ConfigError there names that file:
// exit 2; an inconsistency between them is a std::invalid_argument: exit 1).
#pragma once

#include <string>

#include "scenarios/parser/scenario.h"

namespace stride::runner {

// `source_dir`: the tree with config/ and models/ the run uses.
void PreflightScenario(const scenario::Scenario& scenario, const std::string& source_dir);

// `stride run --hal ethercat`: the bus config must load (a ConfigError naming it), and
// the scenario's controller config must estimate the base with the EKF: ground truth
// never crosses the bus (a ConfigError at the scenario's `controller_config`).
void PreflightEthercat(const scenario::Scenario& scenario, const std::string& source_dir,
                       const std::string& bus_config_path);

}  // namespace stride::runner
