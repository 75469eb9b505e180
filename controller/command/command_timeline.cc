#include "command/command_timeline.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace stride::command {

const char* ToString(Behavior behavior) {
  switch (behavior) {
    case Behavior::kStand: return "stand";
    case Behavior::kWalk: return "walk";
  }
  return "?";
}

CommandTimeline ReadCommandTimeline(const config::StrictMap& parent, const std::string& key,
                                    const CommandLimits* limits) {
  CommandTimeline out;
  if (!parent.Has(key)) {
    parent.Allow(key);
    return out;
  }
  const YAML::Node list = parent.Sequence(key);
  const std::string list_path = parent.path().empty() ? key : parent.path() + "." + key;
  for (size_t i = 0; i < list.size(); ++i) {
    const config::StrictMap m = config::SequenceEntry(list, i, parent.file(), list_path);
    TimelineEntry c;
    c.t = m.RequiredNumber("t", config::NonNegative());
    const auto behavior = m.Required<std::string>("behavior");
    if (behavior == "stand") {
      c.behavior = Behavior::kStand;
    } else if (behavior == "walk") {
      c.behavior = Behavior::kWalk;
    } else {
      m.Fail("behavior", "'" + m.path() + ".behavior' must be stand or walk, not '" + behavior + "'");
    }
    c.gait = m.Optional<std::string>("gait", c.gait);
    const bool name_ok = !c.gait.empty() && c.gait.size() <= 64 &&
                         c.gait.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") == std::string::npos;
    if (!name_ok) {
      m.Fail("gait", "'" + m.path() + ".gait' must be a gait name (lower-case letters, digits, _ and -)");
    }
    const bool check = limits != nullptr && c.behavior == Behavior::kWalk;  // stand ignores gait and velocity
    if (check && std::find(limits->gaits.begin(), limits->gaits.end(), c.gait) == limits->gaits.end()) {
      std::string known;
      for (const auto& g : limits->gaits) known += (known.empty() ? "" : ", ") + g;
      m.Fail(m.Has("gait") ? "gait" : "", "'" + m.path() + ".gait' '" + c.gait +
                                              "' is not in locomotion.gaits of the controller config (known: " + known +
                                              ")");
    }
    if (m.Has("velocity")) {
      c.velocity = m.RequiredArray<3>("velocity");
      for (int i = 0; check && i < 3; ++i) {
        if (std::abs(c.velocity[i]) > limits->velocity[i]) {
          static const char* const kNames[] = {"vx", "vy", "yaw rate"};
          m.Fail("velocity", "'" + m.path() + ".velocity' " + kNames[i] + " = " + config::FormatNumber(c.velocity[i]) +
                                 " is beyond +-" + config::FormatNumber(limits->velocity[i]) +
                                 " (locomotion.command_velocity_limits of the controller config)");
        }
      }
    } else {
      m.Allow("velocity");
    }
    if (!out.empty() && c.t < out.back().t) m.Fail("t", "'" + m.path() + ".t' goes back in time");
    m.Finish();
    out.push_back(c);
  }
  return out;
}

CommandTimeline LoadCommandTimelineFile(const std::string& path, const CommandLimits* limits) {
  const config::StrictMap root(config::LoadYamlFile(path), path, "");
  CommandTimeline timeline = ReadCommandTimeline(root, "commands", limits);
  root.Finish();
  return timeline;
}

std::string FormatCommandTimelineFile(const CommandTimeline& timeline) {
  std::string out = "# command timeline (written by stride run from the scenario's commands)\n";
  if (timeline.empty()) return out + "commands: []\n";
  out += "commands:\n";
  char line[512];
  for (const auto& c : timeline) {
    std::snprintf(line, sizeof line, "  - {t: %.17g, behavior: %s, gait: \"%s\", velocity: [%.17g, %.17g, %.17g]}\n",
                  c.t, ToString(c.behavior), c.gait.c_str(), c.velocity[0], c.velocity[1], c.velocity[2]);
    out += line;
  }
  return out;
}

}  // namespace stride::command
