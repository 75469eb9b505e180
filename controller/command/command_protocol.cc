#include "command/command_protocol.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace stride::command {
namespace {

constexpr const char* kUsage =
    "stand | walk <gait> [vx vy yaw_rate] | velocity <vx> <vy> <yaw_rate> | gait <name> | recover | status | "
    "help";
constexpr std::array<const char*, 3> kAxis{"vx", "vy", "yaw_rate"};
constexpr std::array<const char*, 3> kUnit{"m/s", "m/s", "rad/s"};

// "0-3,6" for the bits of `mask`
std::string CpuList(std::uint64_t mask) {
  std::string out;
  for (int cpu = 0; cpu < 64; ++cpu) {
    if ((mask >> cpu & 1) == 0) continue;
    int last = cpu;
    while (last + 1 < 64 && (mask >> (last + 1) & 1) != 0) ++last;
    if (!out.empty()) out += ',';
    out += std::to_string(cpu);
    if (last > cpu) out += '-' + std::to_string(last);
    cpu = last;
  }
  return out.empty() ? "none" : out;
}

std::vector<std::string> Words(std::string_view line) {
  std::vector<std::string> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.emplace_back(line.substr(start, i - start));
  }
  return words;
}

std::string JoinGaits(const std::vector<std::string>& gaits) {
  std::string out;
  for (size_t i = 0; i < gaits.size(); ++i) out += (i ? ", " : "") + gaits[i];
  return out;
}

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

// parses words[first..first+3) into velocity; "" or what is wrong
std::string ReadVelocity(const std::vector<std::string>& words, size_t first, const std::array<double, 3>& limits,
                         std::array<double, 3>& velocity) {
  for (int i = 0; i < 3; ++i) {
    const std::string& w = words[first + i];
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0') return std::string(kAxis[i]) + " '" + w + "' is not a number";
    if (!std::isfinite(v) || errno == ERANGE) {
      return std::string(kAxis[i]) + " = " + w + " is not a finite number";
    }
    if (std::abs(v) > limits[i]) {
      return std::string(kAxis[i]) + " = " + Number(v) + " " + kUnit[i] + " is beyond the limit +-" +
             Number(limits[i]) + " " + kUnit[i] + " (locomotion.command_velocity_limits)";
    }
    velocity[i] = v;
  }
  return "";
}

int FindGait(const std::vector<std::string>& gaits, const std::string& name) {
  for (size_t i = 0; i < gaits.size(); ++i) {
    if (gaits[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::string Vector(const std::array<double, 3>& v) {
  char buf[96];
  std::snprintf(buf, sizeof(buf), "%.3f,%.3f,%.3f", v[0], v[1], v[2]);
  return buf;
}

std::string GaitName(const std::vector<std::string>& gaits, int g) {
  return g >= 0 && g < static_cast<int>(gaits.size()) ? gaits[g] : "?";
}

}  // namespace

ParseResult ParseCommand(std::string_view line, const std::vector<std::string>& gaits,
                         const std::array<double, 3>& limits) {
  ParseResult r;
  auto fail = [&r](std::string what) {
    r.ok = false;
    r.error = std::move(what);
    return r;
  };
  if (line.size() > kMaxCommandBytes) {
    return fail("command longer than " + std::to_string(kMaxCommandBytes) + " bytes");
  }
  // printable ASCII and blanks only: a NUL would end a number early ("0.3\0junk" read as
  // 0.3), and error replies quote the words, so they never echo raw bytes back
  for (size_t i = 0; i < line.size(); ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    if (c != '\t' && (c < 0x20 || c > 0x7e)) {
      char code[8];
      std::snprintf(code, sizeof(code), "0x%02x", c);
      return fail("byte " + std::to_string(i + 1) + " (" + code + ") is not printable ASCII");
    }
  }
  const std::vector<std::string> words = Words(line);
  if (words.empty()) return fail(std::string("empty command (commands: ") + kUsage + ")");
  const std::string& verb = words[0];
  const size_t args = words.size() - 1;
  auto no_arguments = [&](CommandVerb v) {
    if (args != 0) return fail("'" + verb + "' takes no arguments, got " + std::to_string(args));
    r.ok = true;
    r.command.verb = v;
    return r;
  };
  auto gait_arg = [&](const std::string& name) {
    const int g = FindGait(gaits, name);
    if (g < 0) r.error = "unknown gait '" + name + "' (known: " + JoinGaits(gaits) + ")";
    return g;
  };
  if (verb == "stand") return no_arguments(CommandVerb::kStand);
  if (verb == "status") return no_arguments(CommandVerb::kStatus);
  if (verb == "recover") return no_arguments(CommandVerb::kRecover);
  if (verb == "help") return no_arguments(CommandVerb::kHelp);
  if (verb == "walk") {
    if (args == 0) return fail("'walk' needs a gait: walk <gait> [vx vy yaw_rate] (gaits: " + JoinGaits(gaits) + ")");
    r.command.verb = CommandVerb::kWalk;
    r.command.gait = gait_arg(words[1]);
    if (r.command.gait < 0) return r;
    if (args == 1) {
      r.ok = true;
      return r;
    }
    if (args != 4) {
      return fail("'walk' takes a gait and 0 or 3 numbers (vx vy yaw_rate), got " + std::to_string(args - 1) +
                  " numbers");
    }
    const std::string bad = ReadVelocity(words, 2, limits, r.command.velocity);
    if (!bad.empty()) return fail(bad);
    r.command.has_velocity = true;
    r.ok = true;
    return r;
  }
  if (verb == "velocity") {
    if (args != 3) return fail("'velocity' takes 3 numbers (vx vy yaw_rate), got " + std::to_string(args));
    r.command.verb = CommandVerb::kVelocity;
    const std::string bad = ReadVelocity(words, 1, limits, r.command.velocity);
    if (!bad.empty()) return fail(bad);
    r.command.has_velocity = true;
    r.ok = true;
    return r;
  }
  if (verb == "gait") {
    if (args != 1)
      return fail("'gait' takes one gait name (known: " + JoinGaits(gaits) + "), got " + std::to_string(args) +
                  " arguments");
    r.command.verb = CommandVerb::kGait;
    r.command.gait = gait_arg(words[1]);
    r.ok = r.command.gait >= 0;
    return r;
  }
  return fail("unknown command '" + verb + "' (commands: " + kUsage + ")");
}

ResolveResult ResolveCommand(const ParsedCommand& c, const OperatorRequest& current) {
  ResolveResult r;
  switch (c.verb) {
    case CommandVerb::kStand:
    case CommandVerb::kRecover:
      r.request = current;
      r.request.walk = false;
      r.request.velocity = {};
      r.ok = true;
      return r;
    case CommandVerb::kWalk:
      r.request.walk = true;
      r.request.gait = c.gait;
      if (c.has_velocity) r.request.velocity = c.velocity;
      r.ok = true;
      return r;
    case CommandVerb::kVelocity:
    case CommandVerb::kGait:
      if (!current.walk) {
        r.error = std::string("the robot is commanded to stand, '") +
                  (c.verb == CommandVerb::kGait ? "gait" : "velocity") +
                  "' changes a walk: start with walk <gait> [vx vy yaw_rate]";
        return r;
      }
      r.request = current;
      if (c.verb == CommandVerb::kGait)
        r.request.gait = c.gait;
      else
        r.request.velocity = c.velocity;
      r.ok = true;
      return r;
    case CommandVerb::kStatus:
    case CommandVerb::kHelp: break;
  }
  r.error = "status and help do not command the robot";
  return r;
}

std::string HelpText() { return std::string("commands: ") + kUsage; }

std::string FormatStatus(const ControllerStatus& s, const TickTimingStatus& timing,
                         const std::vector<std::string>& gaits, std::uint64_t accepted, std::uint64_t rejected) {
  char buf[160];
  std::snprintf(buf, sizeof(buf), "t=%.3f ticks=%llu", s.t, static_cast<unsigned long long>(s.ticks));
  std::string out = std::string("ok status ") + buf;
  out += std::string(" stage=") + ToString(s.stage);
  out += std::string(" mode=") + ToString(s.gait_mode);
  out += " gait=" + GaitName(gaits, s.gait);
  out += std::string(" command=") + (s.request.walk ? "walk" : "stand");
  if (s.request.walk) out += " command_gait=" + GaitName(gaits, s.request.gait);
  out += " velocity=" + Vector(s.request.walk ? s.request.velocity : std::array<double, 3>{});
  out += " ramped=" + Vector(s.velocity_ramped);
  out += std::string(" source=") + ToString(s.source);
  out += std::string(" safety=") + (s.safety_latched ? std::string("latched:") + s.safety_reason : "ok");
  if (s.safety_latched) {
    out += std::string(" recover=") + (!s.safety_recoverable          ? "no"
                                       : s.recover_blocker != nullptr ? "not_yet"
                                                                      : "ready");
  }
  std::snprintf(buf, sizeof(buf),
                " safety_trips=%llu recoveries=%llu torque_clamps=%llu position_clamps=%llu wbc_failed=%llu "
                "plans=%llu live_applied=%llu accepted=%llu rejected=%llu",
                static_cast<unsigned long long>(s.safety_trips), static_cast<unsigned long long>(s.recoveries),
                static_cast<unsigned long long>(s.torque_clamps), static_cast<unsigned long long>(s.position_clamps),
                static_cast<unsigned long long>(s.wbc_failed), static_cast<unsigned long long>(s.plans_received),
                static_cast<unsigned long long>(s.live_commands_applied), static_cast<unsigned long long>(accepted),
                static_cast<unsigned long long>(rejected));
  out += buf;
  out += std::string(" pacing=") + (timing.clock_paced ? "clock" : "state");
  std::snprintf(buf, sizeof(buf), " periods=%llu period_median_us=%.1f period_p99_us=%.1f period_max_us=%.1f",
                static_cast<unsigned long long>(timing.period.count), timing.period.median_us, timing.period.p99_us,
                timing.period.max_us);
  out += buf;
  if (timing.clock_paced) {
    std::snprintf(buf, sizeof(buf), " latency_median_us=%.1f latency_p99_us=%.1f latency_max_us=%.1f",
                  timing.latency.median_us, timing.latency.p99_us, timing.latency.max_us);
    out += buf;
  }
  std::snprintf(buf, sizeof(buf), " read_median_us=%.1f read_p99_us=%.1f read_max_us=%.1f", timing.read.median_us,
                timing.read.p99_us, timing.read.max_us);
  out += buf;
  std::snprintf(buf, sizeof(buf),
                " pacing_overruns=%llu sched=%s:%d cpus=", static_cast<unsigned long long>(timing.pacing_overruns),
                timing.policy, timing.priority);
  return out + buf + CpuList(timing.cpus);
}

const char* ToString(CommandSource source) {
  switch (source) {
    case CommandSource::kNone: return "none";
    case CommandSource::kTimeline: return "timeline";
    case CommandSource::kLive: return "live";
  }
  return "?";
}

const char* ToString(ControllerStage stage) {
  switch (stage) {
    case ControllerStage::kConnecting: return "connecting";
    case ControllerStage::kStandingUp: return "standing_up";
    case ControllerStage::kLocomotion: return "locomotion";
    case ControllerStage::kStandingAfterRecovery: return "standing_after_recovery";
  }
  return "?";
}

}  // namespace stride::command
