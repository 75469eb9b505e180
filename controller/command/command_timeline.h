// The operator's command timeline: what the locomotion pipeline should do from which
// time on. It is the `commands:` section of a scenario file and, on its own, a timeline
// file the runner hands to stride-controller (`--commands FILE`):
//
//   commands:
//     - {t: 0.0, behavior: stand}
//     - {t: 4.0, behavior: walk, gait: trot, velocity: [0.4, 0.0, 0.0]}
//
// t [s] of robot time, non-decreasing; behavior stand | walk; gait a gait name (default
// trot; checked against the controller's gait list where that is known); velocity vx, vy
// [m/s] in the heading frame and yaw rate [rad/s] (default zero), finite. Read strictly:
// unknown or missing keys and wrong types are errors naming file:line and the key.
// Not real-time code: the timeline is read before the loop starts.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "command/command_types.h"
#include "config/strict_yaml.h"

namespace stride::command {

enum class Behavior { kStand, kWalk };
const char* ToString(Behavior behavior);

struct TimelineEntry {
  double t = 0.0;  // s, robot time from which this entry holds
  Behavior behavior = Behavior::kStand;
  std::string gait = "trot";         // a name of locomotion.gaits
  std::array<double, 3> velocity{};  // vx, vy [m/s] heading frame, yaw rate [rad/s]

  bool operator==(const TimelineEntry&) const = default;
};

using CommandTimeline = std::vector<TimelineEntry>;

// The sequence under `key` of `parent` (absent: an empty timeline). Throws
// config::ConfigError naming file:line and the key. With `limits`, also the gait of every
// walk entry must be one of limits->gaits and its |velocity| within limits->velocity.
CommandTimeline ReadCommandTimeline(const config::StrictMap& parent, const std::string& key = "commands",
                                    const CommandLimits* limits = nullptr);

// A timeline file: a mapping whose only key is `commands` (limits as above).
CommandTimeline LoadCommandTimelineFile(const std::string& path, const CommandLimits* limits = nullptr);

// The YAML text of a timeline file that LoadCommandTimelineFile reads back exactly
// (numbers written with 17 significant digits).
std::string FormatCommandTimelineFile(const CommandTimeline& timeline);

}  // namespace stride::command
