// The kinematic-inertial EKF's parameters (config/estimation/ekf.yaml), read strictly:
// every key required, unknown keys are errors, each number checked against the range
// in its comment (config::ConfigError naming file:line and key). The defaults equal
// the shipped file (a test proves it); the file sources each noise value.
// Not real-time safe: configuration happens before the control loop starts.
#pragma once

#include <string>

namespace stride::estimation {

struct EkfConfig {
  // process noise (continuous-time densities, estimation/ekf_model.h (P3)), each > 0
  double accel_noise_density = 0.02;     // sigma_f [m/s^2/sqrt(Hz)]
  double gyro_noise_density = 0.002;     // sigma_w [rad/s/sqrt(Hz)]
  double accel_bias_random_walk = 1e-3;  // sigma_bf [m/s^3/sqrt(Hz)]
  double gyro_bias_random_walk = 1e-4;   // sigma_bw [rad/s^2/sqrt(Hz)]
  double foot_random_walk = 0.01;        // sigma_p [m/sqrt(s)], a stance foot's creep
  // impacts: a held accelerometer sample is integrated over the whole tick, so a touch-down
  // spike of one physics step in it is a velocity error of (spike x dt); the velocity
  // variance gets (gain x dt x |f_k - f_k-1|)^2 per tick on top, the larger change of the
  // held sample against its neighbours beyond what the white noise explains
  // (kinematic_inertial_ekf.h). [0, 100]; 0: off
  double accel_change_noise_gain = 1.0;  // [-]
  // measurement noise of the leg kinematics, each > 0
  double encoder_noise_rad = 0.002;   // [rad] per joint angle, through the leg Jacobian
  double kinematics_noise_m = 0.005;  // [m] per axis: model error, the rolling foot
  // initial standard deviations, each > 0
  double init_position_std_m = 0.001;     // [m] the estimate's world frame is defined at start
  double init_velocity_std_mps = 0.1;     // [m/s]
  double init_roll_pitch_std_rad = 0.02;  // [rad] from the IMU's attitude filter
  double init_yaw_std_rad = 0.001;        // [rad] yaw defines the world frame
  double init_accel_bias_std = 0.1;       // [m/s^2]
  double init_gyro_bias_std = 0.01;       // [rad/s]
  double touchdown_foot_std_m = 1.0;      // [m] a foot entering stance is re-initialised with this
  // robustness
  double innovation_gate_chi2 = 16.27;  // [-] Mahalanobis^2 gate per foot (3 dof), (0, 1e6]
  int slip_reanchor_ticks = 10;         // [ticks] a foot rejected this often in a row while
                                        // other feet agree is re-anchored, [1, 10000]
  double divergence_time_s = 0.25;      // [s] every stance foot rejected this long: diverged, (0, 60]
  double max_dt_s = 0.1;                // [s] a larger stamp gap re-initialises the velocity, (0, 1]
  int imu_stale_ticks = 40;             // [ticks] bit-identical IMU readings this often in a row:
                                        // stale, [2, 100000]
  // foot model: the spheres roll with their shanks (a stance foot's centre advances
  // w_foot x r_f up, kinematic_inertial_ekf.h), or stay put (point feet; the synthetic tests)
  bool rolling_feet = true;
  bool operator==(const EkfConfig&) const = default;
};

// Throws std::invalid_argument naming the field.
void Validate(const EkfConfig& config);

EkfConfig LoadEkfConfigFile(const std::string& path);
EkfConfig LoadEkfConfigString(const std::string& yaml_text, const std::string& source_name);

}  // namespace stride::estimation
