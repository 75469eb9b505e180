// stride-sim's drives and IMU as EtherCAT slaves (issue 13 item 4): an emulated bus
// (hal/ethercat/emulator) with the slaves of a bus config, in its order and with its
// identities, and the simulated world behind it.
//
// Lock-step (set the bridge as the bus's lock-step plant, emulated_bus.h): per cyclic
// frame, every drive takes its outputs (CiA 402 and the ANYdrive-style
// command of drive_pdo.h; damping with kd_damping when its ESC is not in OP or its
// sync-manager watchdog tripped: EmulatedDrive). Then AdvancePeriod steps the world one
// control period with each joint's applied command through the sim's drive model
// (drive_model.h: the law at every physics step, the torque and speed limits; its
// command-age watchdog does not act here, the ESC's is the drive's watchdog), draws the
// measured state (the sensor models, once per period) and hands it to the slaves: q, qd,
// the period-mean torque and a torque-limited status to each drive, the reading to the
// IMU; the bus's clock, the slaves' distributed-clock system time, becomes the
// simulated time. The frame then goes back with that state.
// Free-running (real time, no plant set): the frame goes back at once with the state
// of its arrival, and the owner calls AdvancePeriod after sending it: the command then
// acts from the next period on, one cycle later, as on a real bus.
//
// Joint mapping, the inverse of the master's (bus_config.h, q_joint = sign q_drive +
// offset_rad): q_drive = sign (q_joint - offset_rad), qd and tau by sign; a drive's
// applied q* maps back as sign q* + offset_rad, qd* and tau_ff by sign, gains as they are.
//
// AdvancePeriod and AdvanceWithoutFrame do not allocate (MuJoCo's step aside).
#pragma once

#include <array>
#include <memory>

#include "hal/ethercat/bus_config.h"
#include "hal/ethercat/emulator/emulated_bus.h"
#include "sim/sim_world.h"

namespace stride::sim {

class EthercatBridge final : public hal::ethercat::emulator::LockstepPlant {
 public:
  // `world` must outlive the bridge. `kd_damping` [N m s/rad]: the drives' safe
  // damping. Sets the slaves' first measurement (the world's state now) and the bus
  // clock to the world's time. Throws std::invalid_argument for a bus config without a
  // drive per joint or without the IMU.
  EthercatBridge(SimWorld& world, const hal::ethercat::BusConfig& config, double kd_damping);

  hal::ethercat::emulator::EmulatedBus& bus() { return *bus_; }

  // One control period with the drives' applied commands, then the new measurement
  // (called by the bus inside Process in lock-step; by the owner after a frame otherwise).
  void AdvancePeriod(hal::ethercat::emulator::EmulatedBus& bus) override;
  // A period without a frame (the master is gone): the slaves' watchdogs run at the
  // current time, then the world advances as in AdvancePeriod.
  void AdvanceWithoutFrame();

  // The command each joint's drive applies now, in joint order and HAL units.
  hal::JointCommand AppliedCommand() const;
  // kUnstable once a step failed (the world is then not stepped again).
  StepStatus last_step() const { return last_step_; }
  std::uint64_t periods() const { return periods_; }
  // joints whose drive reports watchdog damping / a rejected command (mode byte)
  int WatchdogJoints() const;
  int RejectingJoints() const;
  std::uint64_t watchdog_trips() const;  // sync-manager watchdog trips over all slaves

 private:
  void Measure();

  SimWorld& world_;
  hal::ethercat::BusConfig config_;
  std::unique_ptr<hal::ethercat::emulator::EmulatedBus> bus_;
  std::array<int, hal::kNumJoints> drive_of_joint_{};  // index among the bus's drives
  std::array<int, hal::kNumJoints> slave_of_joint_{};  // index into config_.slaves
  hal::RobotState measured_;
  StepStatus last_step_ = StepStatus::kOk;
  std::uint64_t periods_ = 0;
};

}  // namespace stride::sim
