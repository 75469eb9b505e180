#include "sim/ethercat_loop.h"

#include <time.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

#include "hal/ethercat/raw_socket_link.h"
#include "sim/ethercat_bridge.h"

namespace stride::sim {
namespace {

constexpr std::int64_t kReceiveSliceNs = 50000000;  // the loss checks run at least this often

}  // namespace

int RunEthercatSimulation(const SimRunOptions& o) {
  const auto& sc = o.scenario;
  // the socket first: once the segment exists the controller brings the bus up
  hal::ethercat::RawSocketLink link(o.ethercat_interface);
  SimSession session(o);
  SimWorld& world = session.world();
  hal::ShmServer& server = session.server();
  SimSummary& summary = session.summary();
  summary.transport = "ethercat";
  EthercatBridge bridge(world, o.bus_config, sc.sim.drive.kd_damping);
  const bool lockstep = sc.sim.mode == hal::SyncMode::kLockstep;
  if (lockstep) bridge.bus().set_lockstep_plant(&bridge);
  std::fprintf(stderr, "stride-sim: %d EtherCAT slaves on %s\n", bridge.bus().size(), o.ethercat_interface.c_str());

  const double period = session.period_s();
  const std::uint64_t total_periods = session.total_periods();
  const std::int64_t controller_timeout_ns = std::llround(sc.sim.controller_timeout_s * 1e9);
  const std::int64_t startup_timeout_ns = std::llround(sc.sim.startup_timeout_s * 1e9);

  // what the observer sees before the first period
  hal::RobotState state;
  world.FillState(state);
  server.Heartbeat();
  server.PublishState(state);

  // after a period: depth, the observer's state, the log row (all before the answer)
  double command_received_s = 0.0;
  bool controller_lost = false;
  auto after_period = [&] {
    session.PublishDueDepthFrame();
    world.FillState(state);
    state.sequence = bridge.periods();
    server.Heartbeat();
    server.PublishState(state);
    if (bridge.RejectingJoints() > 0 && summary.commands_rejected++ == 0) {
      summary.first_command_rejected_s = world.time();
      std::fprintf(stderr, "stride-sim: a drive rejected its command's mode at t = %.4f s: it damps\n", world.time());
    }
    LogExtras extras;
    extras.command_sequence = summary.commands;
    extras.command_age_s = world.time() - command_received_s;
    extras.watchdog_joints = bridge.WatchdogJoints();
    extras.controller_lost = controller_lost;
    session.RecordPeriod(extras);
  };

  std::array<std::uint8_t, hal::ethercat::kMaxFrameSize> frame{};
  std::int64_t last_frame_ns = hal::MonotonicNowNs();
  std::optional<std::uint64_t> loss_end_period;
  int exit_code = kExitOk;
  while (bridge.periods() < total_periods) {
    if (controller_lost) {
      bridge.AdvanceWithoutFrame();
      if (bridge.last_step() == StepStatus::kUnstable) break;
      after_period();
      if (bridge.periods() >= *loss_end_period) break;
      continue;
    }
    std::size_t length = 0;
    const hal::ethercat::LinkStatus received =
        link.Receive(frame.data(), length, hal::MonotonicNowNs() + kReceiveSliceNs);
    if (received == hal::ethercat::LinkStatus::kOk) {
      last_frame_ns = hal::MonotonicNowNs();
      ++summary.frames;
      const std::uint64_t cyclic_before = bridge.bus().counters().cyclic_frames;
      const double t_before = world.time();
      const bool answer = bridge.bus().Process(frame.data(), length);
      if (bridge.last_step() == StepStatus::kUnstable) break;
      const bool cyclic = bridge.bus().counters().cyclic_frames != cyclic_before;
      if (cyclic) {
        command_received_s = t_before;
        summary.last_command_s = t_before;
        ++summary.commands;
      }
      if (cyclic && lockstep) {
        // its command moved the world one period; the session ends before the last
        // period's state goes back
        after_period();
        if (bridge.periods() >= total_periods) server.SignalShutdown();
      }
      if (answer && link.Send(frame.data(), length) != hal::ethercat::LinkStatus::kOk) ++summary.link_errors;
      if (cyclic && !lockstep) {
        // real time: the answer went at once; the period runs until the next frame
        bridge.AdvancePeriod(bridge.bus());
        if (bridge.last_step() == StepStatus::kUnstable) break;
        after_period();
        if (bridge.periods() >= total_periods) server.SignalShutdown();
      }
      continue;
    }
    if (received != hal::ethercat::LinkStatus::kTimeout) {
      // the interface is down or the socket failed: count it, and let the loss rule decide
      ++summary.link_errors;
      timespec pause{0, 1000000};
      nanosleep(&pause, nullptr);
    }
    const std::int64_t limit = summary.commands == 0 ? startup_timeout_ns : controller_timeout_ns;
    if (hal::MonotonicNowNs() - last_frame_ns > limit) {
      controller_lost = true;
      summary.controller_lost_at_s = world.time();
      loss_end_period =
          bridge.periods() + static_cast<std::uint64_t>(std::llround(sc.sim.after_controller_loss_s / period));
      std::fprintf(stderr, "stride-sim: controller lost at t = %.4f s (no EtherCAT frame for %.2f s)\n", world.time(),
                   summary.commands == 0 ? sc.sim.startup_timeout_s : sc.sim.controller_timeout_s);
    }
  }
  if (bridge.last_step() == StepStatus::kUnstable) {
    session.ReportUnstable();
    exit_code = kExitUnstable;
  }
  summary.watchdog_trips = bridge.watchdog_trips();
  return session.Finish(exit_code, bridge.periods(), controller_lost);
}

}  // namespace stride::sim
