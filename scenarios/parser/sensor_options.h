// The simulated robot's proprioceptive sensors (scenario `sim: sensors:`): what
// stride-sim puts into the HAL RobotState in place of MuJoCo's exact values.
// `model: ideal` (the default, also when the section is absent) publishes the exact
// values as stride-sim always did; `model: realistic` applies sim/sensors/ with the
// parameters below, every one overridable per scenario. Units SI.
//
// Where the defaults come from (each also commented at its field):
//  [X1] Xsens MTi-100 series (ANYmal's IMU class): gyro noise density 0.01 deg/s/sqrt(Hz),
//       in-run gyro bias stability 10 deg/h, accelerometer noise density 60 ug/sqrt(Hz),
//       accelerometer in-run bias stability 15 ug (MTi-100 technical datasheet MT0503P;
//       the same figures are quoted in config/estimation/ekf.yaml). Cross-check: Xsens
//       knowledge base "RMS noise of accelerometers and gyroscopes" measures 0.0137 m/s^2
//       std at 400 Hz, i.e. about 1e-3 m/s^2/sqrt(Hz) over the 200 Hz band; the MTi-1 lists
//       0.007 deg/s/sqrt(Hz) and 10 deg/h.
//  [X2] Xsens knowledge base "Bias repeatability of gyroscopes": turn-on to turn-on gyro
//       bias +-0.5 deg/s (taken as a 3 sigma bound: 1 sigma 0.17 deg/s).
//  [X3] MTi user manual MT0605P, 4.3 orientation performance: roll/pitch 0.2 deg static,
//       0.3 deg (typ.) to 1.0 deg (max) dynamic for the 100-series VRU; yaw unreferenced.
//  [H1] Hutter et al. 2016, "ANYmal - a highly mobile and dynamic quadrupedal robot"
//       (IROS): ANYdrive torque control bandwidth of more than 70 Hz.
//  [E]  Engineering estimates, not datasheet numbers (named as such at the field).
// A bias random walk density is not on these datasheets (they give the Allan floor, the
// "bias instability" B); the default K = B / sqrt(100 s) makes the walk's 1 sigma reach
// B after 100 s, the usual order of the Allan minimum's averaging time for this class.
#pragma once

#include <array>
#include <string>

namespace stride::scenario {

enum class SensorModel { kIdeal, kRealistic };
enum class AttitudeOutput { kFiltered, kNone };

struct ImuSensorOptions {
  // white noise, continuous-time densities; a sample over dt has sigma = density / sqrt(dt)
  double gyro_noise_density = 1.745e-4;  // rad/s/sqrt(Hz): 0.01 deg/s/sqrt(Hz) [X1]
  double accel_noise_density = 5.88e-4;  // m/s^2/sqrt(Hz): 60 ug/sqrt(Hz) [X1]
  // bias random walks: b(t + dt) = b(t) + K sqrt(dt) n, n ~ N(0, 1) per axis
  double gyro_bias_random_walk = 4.85e-6;   // rad/s^2/sqrt(Hz): 10 deg/h / sqrt(100 s) [X1]
  double accel_bias_random_walk = 1.47e-5;  // m/s^3/sqrt(Hz): 15 ug / sqrt(100 s) [X1]
  // turn-on biases, drawn once per run, 1 sigma per axis
  double gyro_bias_init_std = 2.9e-3;  // rad/s: 0.17 deg/s [X2]
  double accel_bias_init_std = 0.02;   // m/s^2: about 2 mg [E] (MTi-100 class turn-on bias)
  // attitude output (quat_world_imu)
  AttitudeOutput attitude = AttitudeOutput::kFiltered;  // filtered | none (all four numbers 0)
  // roll/pitch error: first-order Gauss-Markov, stationary sigma and correlation time
  double roll_pitch_error_std_rad = 5.2e-3;  // rad: 0.3 deg dynamic (typ.) [X3]
  double roll_pitch_error_tau_s = 10.0;      // s [E]: the filter's gravity-aiding time constant
  // yaw error: integrates the gyro's own z error (bias + white noise); nothing observes
  // yaw (no magnetometer near steel and motors), so it drifts [X3: yaw unreferenced]
  double latency_s = 0.002;  // s [E]: MTi-class output latency of about 2 ms
};

struct EncoderOptions {
  int bits = 18;                       // absolute encoder, 2 pi / 2^bits per step [E]
  double position_noise_rad = 2.4e-5;  // rad, white, before quantisation: about one step [E]
  double velocity_noise_radps = 0.01;  // rad/s, white: one step per 2.5 ms tick [E]
  // zero-position calibration error per joint kind (HAA, HFE, KFE), the same on every leg:
  // q_meas = q_true + offset before noise and quantisation. 0: a calibrated robot (the
  // default). A real robot's joint zeroing is good to a few tenths of a degree [E]; an HFE
  // error of delta moves the leg kinematics' foot height by -delta (x_foot - x_hfe), which
  // changes over each stance as the foot passes under the hip, so the EKF's height drifts
  // (measured: 0.75 deg gives about 2 cm per metre walked;
  // scenarios/static_walk_step_up_drift.yaml)
  std::array<double, 3> calibration_offset_rad{0.0, 0.0, 0.0};
};

struct TorqueSensorOptions {
  double noise_nm = 0.1;       // N m, white [E]: spring-deflection torque sensing
  double bandwidth_hz = 70.0;  // Hz, first-order low-pass of the applied torque [H1]
};

struct SensorOptions {
  SensorModel model = SensorModel::kIdeal;  // ideal | realistic
  ImuSensorOptions imu;
  EncoderOptions encoders;
  TorqueSensorOptions torque;
  // joint readings (encoders and torque) are one EtherCAT process image: one latency,
  // and RobotState::stamp_ns is their sampling time
  double joint_latency_s = 0.001;  // s [E]: drive sampling to controller, under one 2.5 ms cycle
};

const char* ToString(SensorModel model);      // "ideal" | "realistic"
const char* ToString(AttitudeOutput output);  // "filtered" | "none"

}  // namespace stride::scenario
