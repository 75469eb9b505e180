// libFuzzer target: the command protocol (command/command_protocol.h). An input is a
// session: its lines, split at '\n' as the command server splits what a client sends, are
// (a trailing '\r' dropped) parsed, resolved against the request the previous lines left and answered in turn.
// Contract (per line): ParseCommand never fails to answer; an accepted command has a gait
// of the list and a finite velocity within the limits; a refusal says why in printable
// ASCII (replies never echo raw bytes); the status reply is one printable line.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "command/command_protocol.h"
#include "fuzz_support.h"

namespace {

using namespace stride;

// the gaits and limits of config/controller/default.yaml
const std::vector<std::string> kGaits{"trot", "flying_trot", "static_walk",
                                      "pace", "flying_pace", "dynamic_lateral_walk"};
constexpr std::array<double, 3> kLimits{0.6, 0.3, 0.6};

void ExpectPrintable(const std::string& text, const char* what) {
  for (const char c : text) {
    if (c < 0x20 || c > 0x7e) fuzz::Violation(std::string(what) + " holds a non-printable byte: " + text);
  }
}

void ExpectWithinLimits(const std::array<double, 3>& v) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i]) || std::abs(v[i]) > kLimits[i]) fuzz::Violation("velocity beyond the limits");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  command::OperatorRequest current;
  command::ControllerStatus status;
  std::uint64_t accepted = 0, rejected = 0;
  std::size_t start = 0;
  while (start <= input.size()) {
    const std::size_t end = std::min(input.find('\n', start), input.size());
    std::string_view line = input.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);  // as the server does
    const command::ParseResult parsed = command::ParseCommand(line, kGaits, kLimits);
    if (!parsed.ok) {
      if (parsed.error.empty()) fuzz::Violation("a refused line without a reason");
      ExpectPrintable(parsed.error, "an error reply");
      ++rejected;
      continue;
    }
    const command::ParsedCommand& c = parsed.command;
    if (c.verb == command::CommandVerb::kWalk || c.verb == command::CommandVerb::kGait) {
      if (c.gait < 0 || c.gait >= static_cast<int>(kGaits.size())) fuzz::Violation("gait index out of range");
    }
    if (c.has_velocity) ExpectWithinLimits(c.velocity);
    if (c.verb == command::CommandVerb::kStatus || c.verb == command::CommandVerb::kHelp) {
      const std::string reply =
          c.verb == command::CommandVerb::kHelp
              ? command::HelpText()
              : command::FormatStatus(status, command::TickTimingStatus{}, kGaits, accepted, rejected);
      ExpectPrintable(reply, "a reply");
      continue;
    }
    const command::ResolveResult r = command::ResolveCommand(c, current);
    if (!r.ok) {
      if (r.error.empty()) fuzz::Violation("a refused command without a reason");
      ExpectPrintable(r.error, "an error reply");
      ++rejected;
      continue;
    }
    if (r.request.walk && (r.request.gait < 0 || r.request.gait >= static_cast<int>(kGaits.size()))) {
      fuzz::Violation("a walk request with a gait index out of range");
    }
    ExpectWithinLimits(r.request.velocity);
    current = r.request;
    status.request = current;
    status.gait = current.gait;
    ++accepted;
  }
  return 0;
}
