#include "scenarios/parser/sensor_options_reader.h"

namespace stride::scenario {

const char* ToString(SensorModel model) { return model == SensorModel::kIdeal ? "ideal" : "realistic"; }
const char* ToString(AttitudeOutput output) { return output == AttitudeOutput::kFiltered ? "filtered" : "none"; }

namespace {

using config::StrictMap;

ImuSensorOptions ReadImu(const StrictMap& m) {
  ImuSensorOptions o;
  const auto rate = config::Closed(0, 1);    // rad/s/sqrt(Hz), rad/s^2/sqrt(Hz)
  const auto accel = config::Closed(0, 10);  // m/s^2/sqrt(Hz), m/s^3/sqrt(Hz)
  o.gyro_noise_density = m.OptionalNumber("gyro_noise_density", o.gyro_noise_density, rate);
  o.accel_noise_density = m.OptionalNumber("accel_noise_density", o.accel_noise_density, accel);
  o.gyro_bias_random_walk = m.OptionalNumber("gyro_bias_random_walk", o.gyro_bias_random_walk, rate);
  o.accel_bias_random_walk = m.OptionalNumber("accel_bias_random_walk", o.accel_bias_random_walk, accel);
  o.gyro_bias_init_std = m.OptionalNumber("gyro_bias_init_std", o.gyro_bias_init_std, rate);
  o.accel_bias_init_std = m.OptionalNumber("accel_bias_init_std", o.accel_bias_init_std, accel);
  const auto attitude = m.Optional<std::string>("attitude", ToString(o.attitude));
  if (attitude == "filtered") {
    o.attitude = AttitudeOutput::kFiltered;
  } else if (attitude == "none") {
    o.attitude = AttitudeOutput::kNone;
  } else {
    m.Fail("attitude", "'" + m.KeyPath("attitude") + "' must be filtered or none, not '" + attitude + "'");
  }
  o.roll_pitch_error_std_rad =
      m.OptionalNumber("roll_pitch_error_std_rad", o.roll_pitch_error_std_rad, config::Closed(0, 0.5));
  o.roll_pitch_error_tau_s =
      m.OptionalNumber("roll_pitch_error_tau_s", o.roll_pitch_error_tau_s, config::OpenClosed(0, 1e4));
  o.latency_s = m.OptionalNumber("latency_s", o.latency_s, config::Closed(0, 0.1));
  m.Finish();
  return o;
}

EncoderOptions ReadEncoders(const StrictMap& m) {
  EncoderOptions o;
  o.bits = m.OptionalInt("bits", o.bits, 8, 32);
  o.position_noise_rad = m.OptionalNumber("position_noise_rad", o.position_noise_rad, config::Closed(0, 0.1));
  o.velocity_noise_radps = m.OptionalNumber("velocity_noise_radps", o.velocity_noise_radps, config::Closed(0, 10));
  if (m.Has("calibration_offset_rad")) {
    o.calibration_offset_rad = m.RequiredArray<3>("calibration_offset_rad", config::Closed(-0.1, 0.1));
  }
  m.Finish();
  return o;
}

TorqueSensorOptions ReadTorque(const StrictMap& m) {
  TorqueSensorOptions o;
  o.noise_nm = m.OptionalNumber("noise_nm", o.noise_nm, config::Closed(0, 100));
  o.bandwidth_hz = m.OptionalNumber("bandwidth_hz", o.bandwidth_hz, config::OpenClosed(0, 1e5));
  m.Finish();
  return o;
}

}  // namespace

SensorOptions ReadSensorOptions(const StrictMap& m) {
  SensorOptions s;
  const auto model = m.Required<std::string>("model");
  if (model == "ideal") {
    s.model = SensorModel::kIdeal;
  } else if (model == "realistic") {
    s.model = SensorModel::kRealistic;
  } else {
    m.Fail("model", "'" + m.KeyPath("model") + "' must be ideal or realistic, not '" + model + "'");
  }
  // an ideal sensor ignores noise parameters: giving them is a mistake, not a no-op
  if (s.model == SensorModel::kIdeal) {
    for (const char* key : {"imu", "encoders", "torque", "joint_latency_s"}) {
      if (m.Has(key)) {
        m.Fail(key, "'" + m.KeyPath(key) + "' has no effect with 'model: ideal' (use model: realistic)");
      }
    }
  }
  if (m.Has("imu"))
    s.imu = ReadImu(m.Map("imu"));
  else
    m.Allow("imu");
  if (m.Has("encoders"))
    s.encoders = ReadEncoders(m.Map("encoders"));
  else
    m.Allow("encoders");
  if (m.Has("torque"))
    s.torque = ReadTorque(m.Map("torque"));
  else
    m.Allow("torque");
  s.joint_latency_s = m.OptionalNumber("joint_latency_s", s.joint_latency_s, config::Closed(0, 0.1));
  m.Finish();
  return s;
}

}  // namespace stride::scenario
