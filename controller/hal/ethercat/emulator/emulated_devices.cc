#include "hal/ethercat/emulator/emulated_devices.h"

namespace stride::hal::ethercat::emulator {

void EmulatedDrive::StepStateMachine(std::uint16_t cw) {
  using cia402::State;
  const bool reset_edge = (cw & cia402::kCwFaultReset) != 0 && (last_controlword_ & cia402::kCwFaultReset) == 0;
  last_controlword_ = cw;
  if (fault_pending_) {
    fault_pending_ = false;
    ++counters_.faults;
    state_ = State::kFault;
    return;
  }
  // controlword commands (IEC 61800-7-201 table 28), bits 0-3 and 7
  const bool disable_voltage = (cw & 0x0002) == 0 && (cw & 0x0080) == 0;
  const bool shutdown = (cw & 0x0087) == 0x0006;
  const bool switch_on = (cw & 0x008F) == 0x0007;
  const bool enable = (cw & 0x008F) == 0x000F;
  switch (state_) {
    case State::kNotReadyToSwitchOn: state_ = State::kSwitchOnDisabled; break;
    case State::kSwitchOnDisabled:
      if (shutdown) state_ = State::kReadyToSwitchOn;
      break;
    case State::kReadyToSwitchOn:
      // enable operation from here steps through switched on first
      if (switch_on || enable)
        state_ = State::kSwitchedOn;
      else if (disable_voltage)
        state_ = State::kSwitchOnDisabled;
      break;
    case State::kSwitchedOn:
      if (enable)
        state_ = State::kOperationEnabled;
      else if (shutdown)
        state_ = State::kReadyToSwitchOn;
      else if (disable_voltage)
        state_ = State::kSwitchOnDisabled;
      break;
    case State::kOperationEnabled:
      if (shutdown)
        state_ = State::kReadyToSwitchOn;
      else if (switch_on)
        state_ = State::kSwitchedOn;
      else if (disable_voltage)
        state_ = State::kSwitchOnDisabled;
      break;
    case State::kQuickStopActive:
      if (disable_voltage) state_ = State::kSwitchOnDisabled;
      break;
    case State::kFaultReactionActive: state_ = State::kFault; break;
    case State::kFault:
      if (reset_edge) {
        ++counters_.fault_resets;
        state_ = State::kSwitchOnDisabled;
      }
      break;
  }
}

void EmulatedDrive::Update(const std::uint8_t* outputs, bool outputs_valid, bool watchdog_tripped, std::int64_t) {
  const DriveOutputs out = DecodeDriveOutputs(outputs);
  if (outputs_valid) {
    StepStateMachine(out.controlword);
  } else if (fault_pending_) {
    StepStateMachine(last_controlword_);
  }
  status_ = DriveStatus::kOk;
  AppliedCommand a;
  if (!outputs_valid) {
    // no valid outputs (not in OP, or the sync-manager watchdog tripped): the safe state
    a.mode = DriveMode::kDamping;
    a.kd = kd_safe_;
    if (watchdog_tripped) status_ = DriveStatus::kWatchdogDamping;
    ++counters_.damping_updates;
  } else if (state_ != cia402::State::kOperationEnabled) {
    a.mode = DriveMode::kDisabled;  // power stage off: no torque
  } else if (!IsKnown(static_cast<DriveMode>(out.mode))) {
    a.mode = DriveMode::kDamping;
    a.kd = kd_safe_;
    status_ = DriveStatus::kCommandRejected;
  } else {
    a.mode = static_cast<DriveMode>(out.mode);
    a.q_des = out.q_des;
    a.qd_des = out.qd_des;
    a.tau_ff = out.tau_ff;
    a.kp = out.kp;
    a.kd = out.kd;
  }
  applied_ = a;
  applied_.tau = Torque();
}

float EmulatedDrive::Torque() const {
  const AppliedCommand& a = applied_;
  switch (a.mode) {
    case DriveMode::kDisabled: return 0;
    case DriveMode::kDamping: return -a.kd * qd_;
    case DriveMode::kPdTorque: return a.tau_ff + a.kp * (a.q_des - q_) + a.kd * (a.qd_des - qd_);
  }
  return 0;
}

void EmulatedDrive::Sample(std::uint8_t* inputs, std::int64_t) {
  applied_.tau = Torque();  // the law at the plant's state when the frame arrives
  DriveInputs in;
  in.statusword = cia402::Encode(state_);
  const DriveStatus status = measured_ && status_ == DriveStatus::kOk ? plant_status_ : status_;
  in.drive_status = static_cast<std::uint8_t>(status);
  in.q = q_;
  in.qd = qd_;
  in.tau = measured_ ? measured_tau_ : applied_.tau;
  Encode(in, inputs);
}

void EmulatedImu::Update(const std::uint8_t*, bool, bool, std::int64_t) {}

void EmulatedImu::Sample(std::uint8_t* inputs, std::int64_t) {
  ImuInputs in;
  in.status = kImuStatusValid;
  for (int i = 0; i < 4; ++i) in.quat_world_imu[i] = static_cast<float>(reading_.quat_world_imu[i]);
  for (int i = 0; i < 3; ++i) in.gyro_imu[i] = static_cast<float>(reading_.gyro_imu[i]);
  for (int i = 0; i < 3; ++i) in.accel_imu[i] = static_cast<float>(reading_.accel_imu[i]);
  Encode(in, inputs);
}

}  // namespace stride::hal::ethercat::emulator
