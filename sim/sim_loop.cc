#include "sim/sim_loop.h"

#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "sim/ethercat_loop.h"

namespace stride::sim {
namespace {

void SleepUntil(std::int64_t deadline_ns) {
  timespec ts;
  ts.tv_sec = deadline_ns / 1000000000;
  ts.tv_nsec = deadline_ns % 1000000000;
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

int RunSimulation(const SimRunOptions& o) {
  if (!o.ethercat_interface.empty()) return RunEthercatSimulation(o);
  SimSession session(o);
  SimWorld& world = session.world();
  hal::ShmServer* server = &session.server();
  SimSummary& summary = session.summary();
  const auto& sc = o.scenario;
  const hal::SyncMode mode = sc.sim.mode;
  const std::int64_t wall_start = hal::MonotonicNowNs();
  const double period = session.period_s();
  const std::uint64_t total_periods = session.total_periods();
  const std::int64_t controller_timeout_ns = std::llround(sc.sim.controller_timeout_s * 1e9);
  const std::int64_t startup_timeout_ns = std::llround(sc.sim.startup_timeout_s * 1e9);

  // before any command arrives the drives hold damping (the watchdog's state)
  hal::JointCommand command = hal::MakeDampingCommand(0, 0, sc.sim.drive.kd_damping);
  double command_received_s = 0.0;
  bool controller_lost = false;
  std::optional<std::uint64_t> loss_end_period;
  int exit_code = kExitOk;

  hal::RobotState state;
  std::uint64_t period_index = 0;
  const std::int64_t rt_start = hal::MonotonicNowNs();
  while (period_index < total_periods) {
    state.sequence = period_index + 1;
    world.FillMeasuredState(state);
    // a depth frame due now goes out before the state of the same instant
    session.PublishDueDepthFrame();
    server->Heartbeat();
    server->PublishState(state);

    // get the command for this period
    if (!controller_lost) {
      hal::JointCommand incoming;
      bool fresh = false;
      if (mode == hal::SyncMode::kLockstep) {
        // wait in slices: a controller that attached and then stopped beating is lost
        // after controller_timeout_s; one that never attached after startup_timeout_s
        const std::int64_t wait_start = hal::MonotonicNowNs();
        while (true) {
          const hal::WaitResult waited_for = server->WaitForCommand(50000000, incoming);
          fresh = waited_for == hal::WaitResult::kReady;
          if (fresh) break;
          if (waited_for == hal::WaitResult::kError) {
            // the link itself failed: no command can arrive any more
            std::fprintf(stderr, "stride-sim: waiting for a command failed: %s\n",
                         std::strerror(server->errors().last_errno));
            controller_lost = true;
            break;
          }
          const std::int64_t waited = hal::MonotonicNowNs() - wait_start;
          const bool beating = server->ClientHeartbeatAgeNs() <= controller_timeout_ns;
          if (summary.commands > 0 ? (waited > controller_timeout_ns || !beating)
                                   : (waited > startup_timeout_ns || (server->client_attached() && !beating))) {
            controller_lost = true;
            break;
          }
        }
      } else {
        SleepUntil(rt_start + std::llround((period_index + 1) * period * 1e9));
        fresh = server->LatestCommand(incoming) && incoming.sequence != command.sequence;
        const std::int64_t limit = summary.commands == 0 ? startup_timeout_ns : controller_timeout_ns;
        if (!fresh && server->ClientHeartbeatAgeNs() > limit && hal::MonotonicNowNs() - wall_start > limit) {
          controller_lost = true;
        }
      }
      if (fresh) {
        if (!hal::HasKnownModes(incoming)) {
          // the drives reject the unknown modes (damping, status kCommandRejected)
          if (summary.commands_rejected++ == 0) {
            summary.first_command_rejected_s = world.time();
            std::fprintf(stderr,
                         "stride-sim: command %llu has an unknown drive mode at t = %.4f s: those drives damp\n",
                         static_cast<unsigned long long>(incoming.sequence), world.time());
          }
        }
        command = incoming;
        command_received_s = world.time();
        summary.last_command_s = world.time();
        ++summary.commands;
      }
      if (controller_lost) {
        summary.controller_lost_at_s = world.time();
        loss_end_period =
            period_index + static_cast<std::uint64_t>(std::llround(sc.sim.after_controller_loss_s / period));
        std::fprintf(stderr, "stride-sim: controller lost at t = %.4f s (no command for %.2f s)\n", world.time(),
                     summary.commands == 0 ? sc.sim.startup_timeout_s : sc.sim.controller_timeout_s);
      }
    }

    if (world.Step(command, command_received_s) == StepStatus::kUnstable) {
      session.ReportUnstable();
      exit_code = kExitUnstable;
      break;
    }
    ++period_index;
    LogExtras extras;
    extras.command_sequence = command.sequence;
    extras.command_age_s = world.time() - command_received_s;
    extras.watchdog_joints = world.WatchdogJoints();
    extras.controller_lost = controller_lost;
    session.RecordPeriod(extras);
    if (loss_end_period && period_index >= *loss_end_period) break;
  }

  return session.Finish(exit_code, period_index, controller_lost);
}

}  // namespace stride::sim
