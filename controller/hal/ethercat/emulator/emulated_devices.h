// The devices behind emulated ESCs: a joint drive (CiA 402 state machine, the
// ANYdrive-style command of drive_pdo.h, damping when outputs are not valid) and an
// IMU. The plant values (q, qd, optionally the measured torque; the IMU reading) are set
// by whoever owns the physics (a test, or stride-sim: sim/ethercat_bridge.h). Update
// and Sample do not allocate.
#pragma once

#include "hal/ethercat/drive_pdo.h"
#include "hal/ethercat/emulator/emulated_esc.h"

namespace stride::hal::ethercat::emulator {

// What the drive applies this period.
struct AppliedCommand {
  DriveMode mode = DriveMode::kDisabled;
  float q_des = 0, qd_des = 0, tau_ff = 0, kp = 0, kd = 0;
  float tau = 0;  // N m, the torque this law gives at the plant's q, qd
};

struct DriveCounters {
  std::uint64_t damping_updates = 0;  // updates spent damping because outputs were not valid
  std::uint64_t faults = 0;           // faults injected
  std::uint64_t fault_resets = 0;     // fault resets honoured
};

class EmulatedDrive final : public SlaveDevice {
 public:
  // kd_safe: N m s/rad of the damping the drive falls back to
  explicit EmulatedDrive(double kd_safe = 2.0) : kd_safe_(static_cast<float>(kd_safe)) {}

  std::uint16_t outputs_size() const override { return kDriveOutputsSize; }
  std::uint16_t inputs_size() const override { return kDriveInputsSize; }
  void Sample(std::uint8_t* inputs, std::int64_t now_ns) override;
  void Update(const std::uint8_t* outputs, bool outputs_valid, bool watchdog_tripped, std::int64_t now_ns) override;

  // The plant's joint: the drive reports q, qd and, as its torque, its own law at them.
  void set_plant(double q, double qd) {
    q_ = static_cast<float>(q);
    qd_ = static_cast<float>(qd);
    measured_ = false;
  }
  // The plant's joint with the torque it measured [N m] and what it reports about the
  // period (e.g. kTorqueLimited by the plant's drive model): the drive reports these
  // (its own status wins when it is not kOk: watchdog damping, a rejected command).
  void set_measurement(double q, double qd, double tau, DriveStatus plant_status) {
    q_ = static_cast<float>(q);
    qd_ = static_cast<float>(qd);
    measured_tau_ = static_cast<float>(tau);
    plant_status_ = plant_status;
    measured_ = true;
  }
  // fault knob: the drive enters FAULT (statusword bit 3) until a fault reset
  void InjectFault() { fault_pending_ = true; }

  cia402::State state() const { return state_; }
  const AppliedCommand& applied() const { return applied_; }
  DriveStatus status() const { return status_; }
  const DriveCounters& counters() const { return counters_; }

 private:
  void StepStateMachine(std::uint16_t controlword);
  float Torque() const;

  float kd_safe_;
  float q_ = 0, qd_ = 0;
  bool measured_ = false;
  float measured_tau_ = 0;
  DriveStatus plant_status_ = DriveStatus::kOk;
  cia402::State state_ = cia402::State::kSwitchOnDisabled;
  std::uint16_t last_controlword_ = 0;
  bool fault_pending_ = false;
  AppliedCommand applied_;
  DriveStatus status_ = DriveStatus::kOk;
  DriveCounters counters_;
};

class EmulatedImu final : public SlaveDevice {
 public:
  std::uint16_t outputs_size() const override { return 0; }
  std::uint16_t inputs_size() const override { return kImuInputsSize; }
  void Sample(std::uint8_t* inputs, std::int64_t now_ns) override;
  void Update(const std::uint8_t* outputs, bool outputs_valid, bool watchdog_tripped, std::int64_t now_ns) override;

  void set_reading(const ImuReading& reading) { reading_ = reading; }

 private:
  ImuReading reading_;
};

}  // namespace stride::hal::ethercat::emulator
