// The robot's proprioceptive sensors in stride-sim: turns MuJoCo's exact values into
// what the HAL RobotState reports (scenario `sim: sensors:`, sensor_options.h).
//
//   model ideal:     Apply leaves the state untouched (the exact values, bit for bit).
//   model realistic: Record keeps the exact values of every physics step (h) in a ring
//     (torques through the drive's low-pass, torque_sensor_model.h); Apply, once per
//     control period, publishes
//       - joints (encoders, torque): the record joint_latency_s ago (rounded to whole
//         physics steps), encoder_model.h, plus torque noise; stamp_ns = that record's time,
//       - IMU: imu_model.h with dt = the output period, on the mean rate and specific
//         force of the output period's physics steps ending at the record imu.latency_s
//         ago (an integrating IMU's delta-angle and delta-velocity over its sample
//         interval: a touch-down spike of one physics step counts once, as in the
//         velocity it changes; a point sample would count it four times or not at all),
//         the attitude of that newest record.
//     The state carries one stamp (the joints'); the IMU's extra delay is not stamped,
//     as with an IMU on its own bus whose delay the controller does not know.
//     `imu_lag_steps`: how many physics steps the exact IMU values of a record are
//     already older than its joints (1 in stride-sim: MuJoCo's sensordata after mj_step
//     belongs to the state before the step); the IMU delay in records is
//     max(0, round(latency / h) - imu_lag_steps).
// Ground truth (state.truth) is never touched.
//
// Lifecycle: Configure (allocates the ring, may throw std::invalid_argument) -> Reset
// (at the initial state) -> Record per physics step, Apply per control period. Record
// and Apply do not allocate, lock or throw.
#pragma once

#include <cstdint>
#include <vector>

#include "hal/robot_types.h"
#include "scenarios/parser/sensor_options.h"
#include "sim/sensors/encoder_model.h"
#include "sim/sensors/imu_model.h"
#include "sim/sensors/torque_sensor_model.h"

namespace stride::sim::sensors {

// The exact values at one physics step.
struct SensorTruth {
  std::int64_t stamp_ns = 0;          // simulated time of the joint values
  hal::JointVector q{}, qd{}, tau{};  // rad, rad/s, N m (tau: the torque the drive applied)
  ImuTruth imu;
};

class SensorSuite {
 public:
  void Configure(const scenario::SensorOptions& options, std::uint64_t seed, double physics_step_s,
                 double output_period_s, int imu_lag_steps);
  bool realistic() const { return options_.model == scenario::SensorModel::kRealistic; }
  // every model to its start; the history filled with `now` (as if the robot had rested)
  void Reset(const SensorTruth& now);
  void Record(const SensorTruth& sample);  // after each physics step, in time order
  // overwrites stamp_ns, q, qd, tau and imu with the measurements (realistic only)
  void Apply(hal::RobotState& state);

  int joint_delay_steps() const { return joint_delay_; }
  int imu_delay_steps() const { return imu_delay_; }
  int imu_window_steps() const { return imu_window_; }
  const ImuModel& imu() const { return imu_; }
  const EncoderModel& encoders() const { return encoders_; }
  const TorqueSensorModel& torque() const { return torque_; }

 private:
  const SensorTruth& Back(int steps) const;  // 0 = newest record

  scenario::SensorOptions options_;
  double output_period_s_ = 0.0025;
  int joint_delay_ = 0, imu_delay_ = 0;
  int imu_window_ = 1;  // physics steps per output period (the IMU's integration window)
  std::vector<SensorTruth> ring_;
  int head_ = 0;
  ImuModel imu_;
  EncoderModel encoders_;
  TorqueSensorModel torque_;
};

}  // namespace stride::sim::sensors
