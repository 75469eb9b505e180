// The text protocol of the local command interface (stride-controller --command-socket;
// the client is `stride cmd`). One command per line, words separated by blanks:
//
//   stand                           stop: the velocity ramps to zero, swings finish, stand
//   walk <gait> [vx vy yaw_rate]    walk with a gait of locomotion.gaits; no numbers: in place
//   velocity <vx> <vy> <yaw_rate>   new velocity, same gait (while walking)
//   gait <name>                     switch gait (at a stride boundary), same velocity (while walking)
//   recover                         after a recoverable safety latch, with the state sane: stand up
//                                   again from the current pose (the only command taken while latched)
//   status                          stage, gait mode, command, ramped velocity, safety, counters,
//                                   the loop's timing and scheduling
//   help                            this list
//
// vx, vy [m/s] in the heading frame, yaw rate [rad/s], each finite and within
// +-locomotion.command_velocity_limits. Every line gets one reply line: "ok ..." or
// "error: <what is wrong>".
// Parsing and resolving run on the server thread (they allocate); nothing here is
// real-time code.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "command/command_types.h"

namespace stride::command {

inline constexpr std::size_t kMaxCommandBytes = 256;  // one line, without the newline

enum class CommandVerb { kStand, kWalk, kVelocity, kGait, kRecover, kStatus, kHelp };

struct ParsedCommand {
  CommandVerb verb = CommandVerb::kStatus;
  int gait = -1;              // walk, gait: index into the gait list
  bool has_velocity = false;  // walk with numbers, velocity
  std::array<double, 3> velocity{};
};

struct ParseResult {
  bool ok = false;
  ParsedCommand command;
  std::string error;  // when !ok: what is wrong, without the "error: " prefix
};

// Parses and validates one line. `gaits` are the names of locomotion.gaits (in order),
// `limits` locomotion.command_velocity_limits.
ParseResult ParseCommand(std::string_view line, const std::vector<std::string>& gaits,
                         const std::array<double, 3>& limits);

struct ResolveResult {
  bool ok = false;
  OperatorRequest request;
  std::string error;
};

// The request a parsed stand / walk / velocity / gait / recover command makes of the
// pipeline (recover: stand, the robot is stood up and waits for a walk),
// given the request it follows now (`velocity` and `gait` change one part of it and are
// refused while it stands).
ResolveResult ResolveCommand(const ParsedCommand& command, const OperatorRequest& current);

// The help text (one line) and the status reply line ("ok status key=value ..."). Its
// timing keys: pacing=clock|state, periods (count), period_{median,p99,max}_us,
// latency_{median,p99,max}_us (pacing=clock only), read_{median,p99,max}_us,
// pacing_overruns, sched=POLICY:PRIORITY
// and cpus=LIST of the control thread.
std::string HelpText();
std::string FormatStatus(const ControllerStatus& status, const TickTimingStatus& timing,
                         const std::vector<std::string>& gaits, std::uint64_t accepted, std::uint64_t rejected);

}  // namespace stride::command
