#include "sim/ethercat_bridge.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::sim {

using hal::ethercat::BusSlaveConfig;
using hal::ethercat::SlaveType;
using hal::ethercat::emulator::EmulatedBus;

EthercatBridge::EthercatBridge(SimWorld& world, const hal::ethercat::BusConfig& config, double kd_damping)
    : world_(world), config_(config), bus_(EmulatedBus::MakeFromConfig(config, kd_damping)) {
  drive_of_joint_.fill(-1);
  slave_of_joint_.fill(-1);
  int drives = 0, imus = 0;
  for (int n = 0; n < static_cast<int>(config_.slaves.size()); ++n) {
    const BusSlaveConfig& s = config_.slaves[n];
    if (s.type == SlaveType::kImu) {
      ++imus;
      continue;
    }
    if (s.joint >= 0 && s.joint < hal::kNumJoints) {
      drive_of_joint_[s.joint] = drives;
      slave_of_joint_[s.joint] = n;
    }
    ++drives;
  }
  for (int j = 0; j < hal::kNumJoints; ++j) {
    if (drive_of_joint_[j] < 0) {
      throw std::invalid_argument(std::string("the bus config has no drive for joint ") + hal::kJointNames[j]);
    }
  }
  if (imus != 1) throw std::invalid_argument("the bus config must name exactly one IMU");
  Measure();
}

hal::JointCommand EthercatBridge::AppliedCommand() const {
  hal::JointCommand c;
  c.sequence = periods_;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const auto& a = bus_->drive(drive_of_joint_[j]).applied();
    const BusSlaveConfig& s = config_.slaves[slave_of_joint_[j]];
    c.mode[j] = a.mode;
    c.q_des[j] = s.sign * a.q_des + s.offset_rad;
    c.qd_des[j] = s.sign * a.qd_des;
    c.tau_ff[j] = s.sign * a.tau_ff;
    c.kp[j] = a.kp;
    c.kd[j] = a.kd;
  }
  return c;
}

void EthercatBridge::Measure() {
  world_.FillMeasuredState(measured_);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const BusSlaveConfig& s = config_.slaves[slave_of_joint_[j]];
    // the drive reports what the period gave; a watchdog or a rejection it knows itself
    const hal::DriveStatus status = measured_.drive_status[j] == hal::DriveStatus::kTorqueLimited
                                        ? hal::DriveStatus::kTorqueLimited
                                        : hal::DriveStatus::kOk;
    bus_->drive(drive_of_joint_[j])
        .set_measurement(s.sign * (measured_.q[j] - s.offset_rad), s.sign * measured_.qd[j], s.sign * measured_.tau[j],
                         status);
  }
  bus_->imu().set_reading(measured_.imu);
  bus_->set_manual_time_ns(std::llround(world_.time() * 1e9));
}

void EthercatBridge::AdvancePeriod(EmulatedBus&) {
  if (last_step_ == StepStatus::kUnstable) return;
  // the drives' own watchdog is their ESC's: the command is as old as this frame (0)
  last_step_ = world_.Step(AppliedCommand(), world_.time());
  if (last_step_ == StepStatus::kUnstable) return;
  ++periods_;
  Measure();
}

void EthercatBridge::AdvanceWithoutFrame() {
  bus_->Tick();
  AdvancePeriod(*bus_);
}

int EthercatBridge::WatchdogJoints() const {
  int n = 0;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    n += bus_->drive(drive_of_joint_[j]).status() == hal::DriveStatus::kWatchdogDamping;
  }
  return n;
}

int EthercatBridge::RejectingJoints() const {
  int n = 0;
  for (int j = 0; j < hal::kNumJoints; ++j) {
    n += bus_->drive(drive_of_joint_[j]).status() == hal::DriveStatus::kCommandRejected;
  }
  return n;
}

std::uint64_t EthercatBridge::watchdog_trips() const {
  std::uint64_t trips = 0;
  for (int n = 0; n < bus_->size(); ++n) trips += bus_->esc(n).counters().watchdog_trips;
  return trips;
}

}  // namespace stride::sim
