// libFuzzer target: the scenario reader (scenarios/parser/scenario.h, LoadScenario), the
// file stride and stride-sim read first. Contract: any bytes either load or are rejected
// with config::ConfigError naming the file; nothing else escapes, nothing crashes.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "config/strict_yaml.h"
#include "fuzz_support.h"
#include "scenarios/parser/scenario.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = stride::fuzz::WriteInputFile("scenario.yaml", {reinterpret_cast<const char*>(data), size});
  try {
    const stride::scenario::Scenario s = stride::scenario::LoadScenario(path);
    // the timeline never goes back in time (command_timeline.h)
    for (std::size_t i = 1; i < s.commands.size(); ++i) {
      if (s.commands[i].t < s.commands[i - 1].t) stride::fuzz::Violation("commands go back in time");
    }
  } catch (const stride::config::ConfigError& e) {
    stride::fuzz::ExpectNamesFile(e, path);
  }
  return 0;
}
