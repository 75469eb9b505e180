#include "estimation/ekf_config.h"

#include <cmath>
#include <stdexcept>

#include "config/strict_yaml.h"

namespace stride::estimation {
namespace {

void CheckPositive(double value, const char* name) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(std::string("EkfConfig.") + name + " must be a finite number > 0");
  }
}

EkfConfig FromNode(const YAML::Node& root, const std::string& file) {
  using config::OpenClosed;
  using config::Positive;
  const config::StrictMap top(root, file, "");
  const config::StrictMap m = top.Map("ekf");
  EkfConfig c;
  c.accel_noise_density = m.RequiredNumber("accel_noise_density", OpenClosed(0, 100));
  c.gyro_noise_density = m.RequiredNumber("gyro_noise_density", OpenClosed(0, 10));
  c.accel_bias_random_walk = m.RequiredNumber("accel_bias_random_walk", OpenClosed(0, 10));
  c.gyro_bias_random_walk = m.RequiredNumber("gyro_bias_random_walk", OpenClosed(0, 10));
  c.foot_random_walk = m.RequiredNumber("foot_random_walk", OpenClosed(0, 10));
  c.accel_change_noise_gain = m.RequiredNumber("accel_change_noise_gain", config::Closed(0, 100));
  c.encoder_noise_rad = m.RequiredNumber("encoder_noise_rad", OpenClosed(0, 1));
  c.kinematics_noise_m = m.RequiredNumber("kinematics_noise_m", OpenClosed(0, 1));
  c.init_position_std_m = m.RequiredNumber("init_position_std_m", OpenClosed(0, 100));
  c.init_velocity_std_mps = m.RequiredNumber("init_velocity_std_mps", OpenClosed(0, 100));
  c.init_roll_pitch_std_rad = m.RequiredNumber("init_roll_pitch_std_rad", OpenClosed(0, 3.2));
  c.init_yaw_std_rad = m.RequiredNumber("init_yaw_std_rad", OpenClosed(0, 3.2));
  c.init_accel_bias_std = m.RequiredNumber("init_accel_bias_std", OpenClosed(0, 10));
  c.init_gyro_bias_std = m.RequiredNumber("init_gyro_bias_std", OpenClosed(0, 10));
  c.touchdown_foot_std_m = m.RequiredNumber("touchdown_foot_std_m", OpenClosed(0, 100));
  c.innovation_gate_chi2 = m.RequiredNumber("innovation_gate_chi2", OpenClosed(0, 1e6));
  c.slip_reanchor_ticks = m.RequiredInt("slip_reanchor_ticks", 1, 10000);
  c.divergence_time_s = m.RequiredNumber("divergence_time_s", OpenClosed(0, 60));
  c.max_dt_s = m.RequiredNumber("max_dt_s", OpenClosed(0, 1));
  c.imu_stale_ticks = m.RequiredInt("imu_stale_ticks", 2, 100000);
  c.rolling_feet = m.Required<bool>("rolling_feet");
  m.Finish();
  top.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

}  // namespace

void Validate(const EkfConfig& c) {
  CheckPositive(c.accel_noise_density, "accel_noise_density");
  CheckPositive(c.gyro_noise_density, "gyro_noise_density");
  CheckPositive(c.accel_bias_random_walk, "accel_bias_random_walk");
  CheckPositive(c.gyro_bias_random_walk, "gyro_bias_random_walk");
  CheckPositive(c.foot_random_walk, "foot_random_walk");
  if (!(c.accel_change_noise_gain >= 0.0) || !std::isfinite(c.accel_change_noise_gain)) {
    throw std::invalid_argument("EkfConfig.accel_change_noise_gain must be a finite number >= 0");
  }
  CheckPositive(c.encoder_noise_rad, "encoder_noise_rad");
  CheckPositive(c.kinematics_noise_m, "kinematics_noise_m");
  CheckPositive(c.init_position_std_m, "init_position_std_m");
  CheckPositive(c.init_velocity_std_mps, "init_velocity_std_mps");
  CheckPositive(c.init_roll_pitch_std_rad, "init_roll_pitch_std_rad");
  CheckPositive(c.init_yaw_std_rad, "init_yaw_std_rad");
  CheckPositive(c.init_accel_bias_std, "init_accel_bias_std");
  CheckPositive(c.init_gyro_bias_std, "init_gyro_bias_std");
  CheckPositive(c.touchdown_foot_std_m, "touchdown_foot_std_m");
  CheckPositive(c.innovation_gate_chi2, "innovation_gate_chi2");
  CheckPositive(c.divergence_time_s, "divergence_time_s");
  CheckPositive(c.max_dt_s, "max_dt_s");
  if (c.slip_reanchor_ticks < 1) throw std::invalid_argument("EkfConfig.slip_reanchor_ticks must be >= 1");
  if (c.imu_stale_ticks < 2) throw std::invalid_argument("EkfConfig.imu_stale_ticks must be >= 2");
}

EkfConfig LoadEkfConfigFile(const std::string& path) { return FromNode(config::LoadYamlFile(path), path); }

EkfConfig LoadEkfConfigString(const std::string& yaml_text, const std::string& source_name) {
  return FromNode(config::LoadYamlString(yaml_text, source_name), source_name);
}

}  // namespace stride::estimation
