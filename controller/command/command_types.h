// The values that cross between the command server thread (controller/app/command_server.h)
// and the 400 Hz tick: all fixed-size and trivially copyable, handed over through
// TripleBuffers (lock-free, no allocation, no waiting on either side).
//
//   server --CommandChannel::commands--> tick   the newest resolved live command
//   tick   --CommandChannel::status-->   server a snapshot published every tick
//   loop   --CommandChannel::timing-->   server the loop's timing, ten times a second
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/duration_histogram.h"
#include "common/triple_buffer.h"
#include "gait/gait_scheduler.h"

namespace stride::command {

// What operator commands may ask for: the gait names (locomotion.gaits, in order) and
// |vx| [m/s], |vy| [m/s], |yaw rate| [rad/s] (locomotion.command_velocity_limits).
struct CommandLimits {
  std::vector<std::string> gaits;
  std::array<double, 3> velocity{};
};

// How the command server treats its clients (the `command_socket:` section of the
// controller config). Every line a client sends is carried out, in order, whether or
// not it reads its replies; what is bounded is what the server does for it.
struct ServerConfig {
  int max_clients = 8;              // [1, 64] connections served at once; one more closes the longest idle
  double idle_timeout_s = 300.0;    // s wall in (0, 86400]: a client that sent and read nothing this long is closed
  int reply_buffer_bytes = 65536;   // [1024, 16777216] replies queued for a client that does not read;
                                    // beyond, replies are dropped (counted, the client is told), commands are not
  double max_lines_per_s = 2000.0;  // lines per s per client in [1, 1e6] (a bucket of one second's worth):
                                    // beyond, the server reads that client more slowly (back-pressure, counted)

  bool operator==(const ServerConfig&) const = default;
};

// What the command server did (controller_summary.json, socket_*).
struct ServerCounters {
  std::uint64_t accepted = 0, rejected = 0;  // command lines carried out / refused with an error reply
  std::uint64_t replies_dropped = 0;         // replies not delivered: the client did not read them or had gone
  std::uint64_t clients_throttled = 0;       // times a client sent faster than max_lines_per_s and was read slower
  std::uint64_t clients_evicted = 0;         // closed to make room for a new client (all slots taken)
  std::uint64_t clients_timed_out = 0;       // closed after idle_timeout_s
  std::uint64_t clients_served = 0;          // connections accepted
};

// What the operator asks of the locomotion pipeline, resolved: `gait` indexes
// locomotion.gaits (the order of the config list). When !walk, gait and velocity are
// ignored (the robot stops and stands).
struct OperatorRequest {
  bool walk = false;
  int gait = 0;
  std::array<double, 3> velocity{};  // vx, vy [m/s] heading frame, yaw rate [rad/s]
};

// Where the request the tick executes came from.
enum class CommandSource : std::uint8_t { kNone, kTimeline, kLive };
const char* ToString(CommandSource source);

// One live command; `seq` counts up from 1 per server. `recover_requests` counts the
// operator's accepted `recover` commands (never decreases: a later command published
// before the tick picked the recover up still carries it).
struct LiveCommand {
  std::uint64_t seq = 0;
  OperatorRequest request;
  std::uint64_t recover_requests = 0;
};

enum class ControllerStage : std::uint8_t {
  kConnecting,             // no robot state yet
  kStandingUp,             // the stand-up behaviour (commands wait for the locomotion pipeline)
  kLocomotion,             // the locomotion pipeline follows the operator
  kStandingAfterRecovery,  // the stand-up behaviour after a `recover` from a latch while walking:
                           // the robot stands; walking needs a controller restart
};
const char* ToString(ControllerStage stage);

// The tick's state as the operator sees it (one snapshot per tick).
struct ControllerStatus {
  std::uint64_t ticks = 0;
  double t = 0.0;  // s, robot state stamp
  ControllerStage stage = ControllerStage::kConnecting;
  gait::GaitMode gait_mode = gait::GaitMode::kStand;
  int gait = 0;             // gait the scheduler runs (locomotion.gaits index)
  OperatorRequest request;  // what the pipeline is following
  CommandSource source = CommandSource::kNone;
  std::array<double, 3> velocity_ramped{};  // vx, vy [m/s], yaw rate [rad/s] after the ramp
  std::uint64_t live_seq_applied = 0;       // newest live command the tick picked up
  std::uint64_t live_commands_applied = 0;
  bool safety_latched = false;
  const char* safety_reason = "none";     // a static string (app::ToString(SafetyReason))
  bool safety_recoverable = false;        // latched for a reason `recover` may end
  const char* recover_blocker = nullptr;  // latched: why the state is not sane to stand up from (static), or null
  std::uint64_t recoveries = 0;
  std::uint64_t safety_trips = 0, torque_clamps = 0, position_clamps = 0;
  std::uint64_t wbc_failed = 0, plans_received = 0;
};

// The control loop's timing (app/controller_runtime.h) as the operator sees it.
struct TickTimingStatus {
  bool clock_paced = false;            // real time: the loop's absolute clock paces it; else the robot's states
  common::DurationSummary period;      // us between consecutive wake-ups (lock-step: states)
  common::DurationSummary latency;     // us from a tick's slot to its wake-up (clock-paced only)
  common::DurationSummary read;        // us in ReadState: waiting for the state, or the bus round trip
  std::uint64_t pacing_overruns = 0;   // slots skipped: the loop was not ready before they passed
  const char* policy = "SCHED_OTHER";  // the control thread's scheduling policy (a static string)
  int priority = 0;                    // its priority (SCHED_FIFO: 1-99)
  std::uint64_t cpus = 0;              // the CPUs 0-63 it may run on, one bit each
};

// Both directions of the handover; owned by the app (outlives the loop and the server).
struct CommandChannel {
  common::TripleBuffer<LiveCommand> commands;     // writer: server thread, reader: tick
  common::TripleBuffer<ControllerStatus> status;  // writer: tick, reader: server thread
  common::TripleBuffer<TickTimingStatus> timing;  // writer: control thread (the loop), reader: server thread
};

}  // namespace stride::command
