// Independent truth for the kinematic-inertial EKF: an analytic base trajectory (ZYX
// angles and position as sums of sines, so velocity, rates and accelerations are exact),
// feet fixed in the world while in stance and on arcs in swing (a trot, or all four
// standing), joint angles from the robot model by inverse kinematics, and the IMU
// readings an ideal IMU at the model's `imu` site gives (specific force and rate in its
// frame, its attitude). Noise, biases and faults are added by the caller.
#pragma once

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <random>

#include <string>
#include "estimation/ekf_model.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::estimation::testing_util {

inline std::string EkfRobotPath() { return std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml"; }

// x(t) = A sin(w t + phase) + rate t
struct Wave {
  double amplitude = 0.0, omega = 0.0, phase = 0.0, rate = 0.0;
  double f(double t) const { return amplitude * std::sin(omega * t + phase) + rate * t; }
  double df(double t) const { return amplitude * omega * std::cos(omega * t + phase) + rate; }
  double ddf(double t) const { return -amplitude * omega * omega * std::sin(omega * t + phase); }
};

struct BaseMotion {
  Eigen::Vector3d p0{0.0, 0.0, 0.54};
  std::array<Wave, 3> position{};  // x, y, z offsets [m]
  Wave yaw, pitch, roll;           // [rad]
};

struct BaseTruth {
  Eigen::Vector3d p, v, a;                   // base origin, world [m, m/s, m/s^2]
  Eigen::Matrix3d R;                         // R_world_base
  Eigen::Vector3d omega_world, alpha_world;  // [rad/s, rad/s^2]
};

inline BaseTruth EvaluateBase(const BaseMotion& m, double t) {
  BaseTruth b;
  for (int i = 0; i < 3; ++i) {
    b.p[i] = m.p0[i] + m.position[i].f(t);
    b.v[i] = m.position[i].df(t);
    b.a[i] = m.position[i].ddf(t);
  }
  const double psi = m.yaw.f(t), th = m.pitch.f(t), ph = m.roll.f(t);
  const double dpsi = m.yaw.df(t), dth = m.pitch.df(t), dph = m.roll.df(t);
  const double ddpsi = m.yaw.ddf(t), ddth = m.pitch.ddf(t), ddph = m.roll.ddf(t);
  const Eigen::Matrix3d Rz = Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d Ry = Eigen::AngleAxisd(th, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d Rx = Eigen::AngleAxisd(ph, Eigen::Vector3d::UnitX()).toRotationMatrix();
  b.R = Rz * Ry * Rx;
  const Eigen::Vector3d ez = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d ey1 = Rz * Eigen::Vector3d::UnitY();
  const Eigen::Vector3d ex2 = Rz * Ry * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d w_zy = dpsi * ez + dth * ey1;
  b.omega_world = w_zy + dph * ex2;
  b.alpha_world = ddpsi * ez + ddth * ey1 + dth * (dpsi * ez).cross(ey1) + ddph * ex2 + dph * w_zy.cross(ex2);
  return b;
}

enum class Pattern { kStand, kTrot };

struct SyntheticTick {
  hal::RobotState state;  // ideal readings (q, imu, stamp)
  std::array<bool, hal::kNumLegs> stance{};
  model::BaseState base;  // truth of the base
  EkfState x;             // truth in the filter's state (biases 0)
  std::array<Eigen::Vector3d, hal::kNumLegs> p_world_foot{};
};

class SyntheticRobot {
 public:
  static constexpr double kDt = 0.0025;       // 400 Hz
  static constexpr double kTrotPeriod = 0.6;  // s, each diagonal pair stands half of it

  SyntheticRobot(const model::RobotModel& model, const BaseMotion& motion, Pattern pattern)
      : model_(model), data_(model), motion_(motion), pattern_(pattern) {
    const mjModel* m = model.mj();
    const int site = mj_name2id(m, mjOBJ_SITE, "imu");
    r_base_imu_ = Eigen::Map<const Eigen::Vector3d>(m->site_pos + 3 * site);
    R_base_imu_ = Eigen::Quaterniond(m->site_quat[4 * site], m->site_quat[4 * site + 1], m->site_quat[4 * site + 2],
                                     m->site_quat[4 * site + 3])
                      .toRotationMatrix();
    g_ = Eigen::Map<const Eigen::Vector3d>(m->opt.gravity);
    // nominal feet: the stand keyframe's, relative to the base, put on the ground
    q_ = model.KeyframeJoints("stand");
    model::SetState(model, data_, model::BaseState{}, q_, model::Vector12::Zero());
    const BaseTruth b0 = EvaluateBase(motion_, 0.0);
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      nominal_[leg] = model::FootPosition(model, data_, leg);
      nominal_[leg].z() = 0.0;
      const Eigen::Vector3d p = b0.p + b0.R * nominal_[leg];
      foot_[leg] = Eigen::Vector3d(p.x(), p.y(), kFootRadius);
      liftoff_[leg] = foot_[leg];
    }
  }

  const Eigen::Vector3d& r_base_imu() const { return r_base_imu_; }

  // The truth at tick k (t = k dt); call with k = 0, 1, 2, ... in order.
  SyntheticTick Step(std::int64_t k) {
    const double t = static_cast<double>(k) * kDt;
    const BaseTruth b = EvaluateBase(motion_, t);
    SyntheticTick out;
    // feet
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      bool stance = true;
      double swing_phase = 0.0;
      if (pattern_ == Pattern::kTrot) {
        // LF + RH stand in the first half of the period, RF + LH in the second; the first
        // half period everything stands
        const bool pair_a = leg == 0 || leg == 3;
        const double phase = std::fmod(t, kTrotPeriod) / kTrotPeriod;
        const bool first_half = phase < 0.5;
        stance = t < kTrotPeriod || first_half == pair_a;
        swing_phase = (first_half ? phase : phase - 0.5) * 2.0;
      }
      if (stance && !stance_prev_[leg]) foot_[leg] = target_[leg];
      if (!stance) {
        if (stance_prev_[leg]) {
          liftoff_[leg] = foot_[leg];
          // touch down where the nominal foot will be at mid-stance
          const double t_mid = t + 0.75 * kTrotPeriod;  // touch-down after half a period, then mid-stance
          const BaseTruth bm = EvaluateBase(motion_, t_mid);
          const Eigen::Vector3d p = bm.p + bm.R * nominal_[leg];
          target_[leg] = Eigen::Vector3d(p.x(), p.y(), kFootRadius);
        }
        const double s = swing_phase * swing_phase * (3.0 - 2.0 * swing_phase);
        foot_[leg] = liftoff_[leg] + s * (target_[leg] - liftoff_[leg]);
        foot_[leg].z() = kFootRadius + kSwingHeight * std::sin(M_PI * swing_phase);
      }
      out.stance[leg] = stance;
      stance_prev_[leg] = stance;
      out.p_world_foot[leg] = foot_[leg];
    }
    // joints: inverse kinematics of the feet in the base frame, warm-started
    for (int iteration = 0; iteration < 30; ++iteration) {
      model::SetState(model_, data_, model::BaseState{}, q_, model::Vector12::Zero());
      double worst = 0.0;
      model::Matrix3x18 J;
      for (int leg = 0; leg < hal::kNumLegs; ++leg) {
        const Eigen::Vector3d target = b.R.transpose() * (foot_[leg] - b.p);
        const Eigen::Vector3d e = target - model::FootPosition(model_, data_, leg);
        worst = std::max(worst, e.norm());
        model::FootJacobian(model_, data_, leg, J);
        q_.segment<3>(3 * leg) += J.block<3, 3>(0, 6 + 3 * leg).fullPivLu().solve(e);
      }
      if (worst < 1e-12) break;
    }
    // IMU
    const Eigen::Matrix3d R_wi = b.R * R_base_imu_;
    const Eigen::Vector3d c = b.R * r_base_imu_;
    const Eigen::Vector3d a_imu = b.a + b.alpha_world.cross(c) + b.omega_world.cross(b.omega_world.cross(c));
    const Eigen::Vector3d f = R_wi.transpose() * (a_imu - g_);
    const Eigen::Vector3d w = R_wi.transpose() * b.omega_world;
    const Eigen::Quaterniond q_wi(R_wi);
    hal::RobotState& s = out.state;
    s.sequence = static_cast<std::uint64_t>(k + 1);
    s.stamp_ns = 2500000 * k;
    for (int j = 0; j < hal::kNumJoints; ++j) s.q[j] = q_[j];
    for (int i = 0; i < 3; ++i) {
      s.imu.accel_imu[i] = f[i];
      s.imu.gyro_imu[i] = w[i];
    }
    s.imu.quat_world_imu = {q_wi.w(), q_wi.x(), q_wi.y(), q_wi.z()};
    // truth
    const Eigen::Quaterniond q_wb(b.R);
    out.base.p_world_base = b.p;
    out.base.v_world_base = b.v;
    out.base.quat_world_base = Eigen::Vector4d(q_wb.w(), q_wb.x(), q_wb.y(), q_wb.z());
    out.base.omega_base = b.R.transpose() * b.omega_world;
    out.x.r_world_imu = b.p + c;
    out.x.v_world_imu = b.v + b.omega_world.cross(c);
    out.x.q_world_imu = q_wi;
    out.x.p_world_foot = foot_;
    return out;
  }

  // Moves a foot in the world (a slip), from the next Step on.
  void MoveFoot(int leg, const Eigen::Vector3d& delta) { foot_[leg] += delta; }

 private:
  static constexpr double kFootRadius = 0.03;
  static constexpr double kSwingHeight = 0.08;
  const model::RobotModel& model_;
  model::RobotData data_;
  BaseMotion motion_;
  Pattern pattern_;
  Eigen::Vector3d r_base_imu_, g_;
  Eigen::Matrix3d R_base_imu_;
  model::Vector12 q_;
  std::array<Eigen::Vector3d, hal::kNumLegs> nominal_{}, foot_{}, liftoff_{}, target_{};
  std::array<bool, hal::kNumLegs> stance_prev_{true, true, true, true};
};

// Sensor noise and biases added to the ideal readings (seeded).
struct SensorNoise {
  double accel_density = 0.0;                            // m/s^2/sqrt(Hz): per-sample sigma = density / sqrt(dt)
  double gyro_density = 0.0;                             // rad/s/sqrt(Hz)
  double accel_bias_walk = 0.0;                          // m/s^3/sqrt(Hz)
  double gyro_bias_walk = 0.0;                           // rad/s^2/sqrt(Hz)
  double encoder_rad = 0.0;                              // per-sample sigma
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // IMU frame, initial
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
};

class NoisySensors {
 public:
  NoisySensors(const SensorNoise& noise, unsigned seed) : n_(noise), rng_(seed) {
    b_f_ = noise.accel_bias;
    b_w_ = noise.gyro_bias;
  }
  // Corrupts the readings of one tick; the truth's biases are set in tick.x.
  void Apply(SyntheticTick& tick, double dt) {
    const double sf = n_.accel_density / std::sqrt(dt), sw = n_.gyro_density / std::sqrt(dt);
    for (int i = 0; i < 3; ++i) {
      tick.state.imu.accel_imu[i] += b_f_[i] + sf * normal_(rng_);
      tick.state.imu.gyro_imu[i] += b_w_[i] + sw * normal_(rng_);
    }
    for (int j = 0; j < hal::kNumJoints; ++j) tick.state.q[j] += n_.encoder_rad * normal_(rng_);
    tick.x.b_accel_imu = b_f_;
    tick.x.b_gyro_imu = b_w_;
    // the biases walk on after this sample
    for (int i = 0; i < 3; ++i) {
      b_f_[i] += n_.accel_bias_walk * std::sqrt(dt) * normal_(rng_);
      b_w_[i] += n_.gyro_bias_walk * std::sqrt(dt) * normal_(rng_);
    }
  }
  double Normal() { return normal_(rng_); }

 private:
  SensorNoise n_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d b_f_, b_w_;
};

}  // namespace stride::estimation::testing_util
