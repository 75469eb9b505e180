// libFuzzer target: stride-controller's configuration loaders. The first line of an input
// names the loader, the rest is the YAML file it reads:
//   controller  app::LoadControllerConfig (config/controller/*.yaml), then CheckAgainstModel
//   gait | motion | torso | foothold | swing | wbc | contact | perception
//               the module files that config names (config/<module>/*.yaml)
//   timeline    command::LoadCommandTimelineFile (the runner's --timeline file); a loaded
//               timeline is written back with FormatCommandTimelineFile and must read back equal
// Contract: any bytes either load or are rejected with config::ConfigError (naming the
// file) or, from a module's Validate, std::invalid_argument; nothing else escapes.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "app/controller_config.h"
#include "command/command_timeline.h"
#include "config/strict_yaml.h"
#include "estimation/contact_config.h"
#include "foothold/foothold_config.h"
#include "fuzz_support.h"
#include "gait/gait_pattern.h"
#include "motion/motion_config.h"
#include "motion/torso_control.h"
#include "perception/perception_config.h"
#include "swing/swing_trajectory.h"
#include "wbc/wbc_config.h"

namespace {

using namespace stride;

// the checks of stride-controller's start-up that need the model: ANYmal's drives, keyframes
void LoadController(const std::string& path) {
  const app::ControllerConfig c = app::LoadControllerConfig(path);
  app::CheckAgainstModel(path, c, 80.0, {"stand", "crouch"});
  const command::CommandLimits limits = app::CommandLimitsOf(c.locomotion);
  if (limits.gaits.empty()) fuzz::Violation("a loaded controller config has no gaits");
}

void LoadTimeline(const std::string& path) {
  const command::CommandTimeline timeline = command::LoadCommandTimelineFile(path);
  const std::string again = fuzz::WriteInputFile("timeline_again.yaml", command::FormatCommandTimelineFile(timeline));
  if (command::LoadCommandTimelineFile(again) != timeline) {
    fuzz::Violation("FormatCommandTimelineFile does not read back equal");
  }
}

using Loader = void (*)(const std::string& path);
constexpr std::pair<std::string_view, Loader> kLoaders[] = {
    {"controller", LoadController},
    {"gait", [](const std::string& p) { gait::LoadGaitPattern(p); }},
    {"motion", [](const std::string& p) { motion::LoadMotionConfig(p); }},
    {"torso", [](const std::string& p) { motion::LoadTorsoControlConfig(p); }},
    {"foothold", [](const std::string& p) { foothold::LoadFootholdConfigFile(p); }},
    {"swing", [](const std::string& p) { swing::LoadSwingConfigFile(p); }},
    {"wbc", [](const std::string& p) { wbc::LoadWbcConfig(p); }},
    {"contact", [](const std::string& p) { estimation::LoadContactConfigFile(p); }},
    {"perception", [](const std::string& p) { perception::LoadPerceptionConfigFile(p); }},
    {"timeline", LoadTimeline},
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  if (newline == std::string_view::npos) return 0;
  const std::string_view loader = input.substr(0, newline);
  const std::string path = fuzz::WriteInputFile("config.yaml", input.substr(newline + 1));
  try {
    const auto* entry =
        std::find_if(std::begin(kLoaders), std::end(kLoaders), [&](const auto& l) { return l.first == loader; });
    if (entry == std::end(kLoaders)) return -1;  // not an input of this target: kept out of the corpus
    entry->second(path);
  } catch (const config::ConfigError& e) {
    fuzz::ExpectNamesFile(e, path);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
