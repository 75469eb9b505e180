// Set-ups shared by the EKF tests (estimation/ and app/): the shipped filter
// configuration made to match the synthetic robot, the sensor noise of a MEMS IMU at
// its datasheet floor, and a trotting base motion (ekf_synthetic.h is the truth).
#pragma once

#include <cmath>

#include "ekf_synthetic.h"
#include "estimation/ekf_config.h"
#include "test_support/test_paths.h"

namespace stride::estimation::testing_util {

// config/estimation/ekf.yaml with fixed foot centres: the synthetic robot's feet do not
// roll (ekf_synthetic.h holds each stance foot's centre still)
inline EkfConfig ShippedEkfConfig() {
  EkfConfig c = LoadEkfConfigFile(stride::testing::SourcePath("config/estimation/ekf.yaml"));
  c.rolling_feet = false;
  return c;
}

// sensor noise of a MEMS IMU at its datasheet floor (below what the filter assumes)
inline SensorNoise DatasheetNoise() {
  SensorNoise n;
  n.accel_density = 6e-4;   // MTi-100: 60 ug/sqrt(Hz)
  n.gyro_density = 1.7e-4;  // 0.01 deg/s/sqrt(Hz)
  n.encoder_rad = 2e-4;
  return n;
}

// trotting at 0.3 m/s forward with a surge, sway, bounce and small yaw, pitch and roll
inline BaseMotion TrotMotion() {
  BaseMotion m;
  m.position[0] = {0.02, 2 * M_PI * 1.0, 0.0, 0.3};
  m.position[1] = {0.02, 2 * M_PI * 0.5, 0.3, 0.0};
  m.position[2] = {0.01, 2 * M_PI * 1.7, 0.0, 0.0};
  m.yaw = {0.1, 2 * M_PI * 0.3, 0.0, 0.0};
  m.pitch = {0.05, 2 * M_PI * 0.8, 0.5, 0.0};
  m.roll = {0.05, 2 * M_PI * 1.1, 1.0, 0.0};
  return m;
}

}  // namespace stride::estimation::testing_util
