// Independent truth for the contact estimator: MuJoCo simulating the robot on a floor
// (the same MJCF the controller models), driven like stride-sim drives it (a joint PD
// plus feed-forward evaluated at every 0.5 ms physics step, clipped at 80 N m, the
// measured torque = the last applied one), 400 Hz ticks of five physics steps. The
// contact forces MuJoCo applies to the foot geoms, averaged over the tick's physics
// steps and rotated to the world frame, are the truth.
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "hal/robot_types.h"
#include "model/robot_model.h"
#include "test_support/test_paths.h"

namespace stride::estimation::testing_util {

inline std::string RobotPath() { return stride::testing::SourcePath("models/anymal/anymal.xml"); }

// Floor scene in the test's scratch folder; the include path is relative to it.
inline std::string WriteFloorScene() {
  const std::string dir = stride::testing::ScratchDir();
  const std::string include = std::filesystem::relative(RobotPath(), dir).string();
  const std::string path = dir + "/contact_floor.xml";
  std::ofstream(path) << "<mujoco><include file=\"" << include << "\"/><worldbody>"
                      << "<geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" contype=\"0\" "
                      << "conaffinity=\"1\"/></worldbody></mujoco>";
  return path;
}

struct DriveCommand {
  model::Vector12 q_des = model::Vector12::Zero();
  model::Vector12 tau_ff = model::Vector12::Zero();
  model::Vector12 kp = model::Vector12::Constant(300.0);  // N m / rad
  model::Vector12 kd = model::Vector12::Constant(8.0);    // N m s / rad
};

struct Truth {
  std::array<Eigen::Vector3d, hal::kNumLegs> f_world_foot{};  // N, force on the foot, tick mean
  std::array<bool, hal::kNumLegs> contact{};                  // a foot contact in any physics step
};

class ContactSim {
 public:
  static constexpr int kSubsteps = 5;  // 0.5 ms physics, 400 Hz ticks

  ContactSim() {
    char error[1000] = "";
    m_ = mj_loadXML(WriteFloorScene().c_str(), nullptr, error, sizeof(error));
    if (!m_) throw std::runtime_error(std::string("scene: ") + error);
    d_ = mj_makeData(m_);
    mj_resetDataKeyframe(m_, d_, mj_name2id(m_, mjOBJ_KEY, "stand"));
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      foot_geom_[leg] = mj_name2id(m_, mjOBJ_GEOM, (std::string(hal::kLegNames[leg]) + "_foot").c_str());
      if (foot_geom_[leg] < 0) throw std::runtime_error("no foot geom");
    }
    mj_forward(m_, d_);
  }
  ~ContactSim() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  ContactSim(const ContactSim&) = delete;
  ContactSim& operator=(const ContactSim&) = delete;

  double dt_tick() const { return kSubsteps * m_->opt.timestep; }
  const mjData* d() const { return d_; }

  // One 400 Hz tick; returns the truth of the tick.
  Truth Step(const DriveCommand& c) {
    Truth truth;
    for (auto& f : truth.f_world_foot) f.setZero();
    for (int s = 0; s < kSubsteps; ++s) {
      for (int j = 0; j < hal::kNumJoints; ++j) {
        const double tau = c.tau_ff[j] + c.kp[j] * (c.q_des[j] - d_->qpos[7 + j]) - c.kd[j] * d_->qvel[6 + j];
        d_->ctrl[j] = std::clamp(tau, -80.0, 80.0);
      }
      mj_step(m_, d_);
      for (int k = 0; k < d_->ncon; ++k) {
        const mjContact& con = d_->contact[k];
        for (int leg = 0; leg < hal::kNumLegs; ++leg) {
          const bool first = con.geom1 == foot_geom_[leg];
          if (!first && con.geom2 != foot_geom_[leg]) continue;
          mjtNum f[6];
          mj_contactForce(m_, d_, k, f);
          // contact frame rows: normal (geom1 -> geom2), tangents; the force acts on geom2
          const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
          const Eigen::Vector3d f_world = frame.transpose() * Eigen::Vector3d(f[0], f[1], f[2]);
          truth.f_world_foot[leg] += (first ? -f_world : f_world) / kSubsteps;
          truth.contact[leg] = true;
        }
      }
    }
    return truth;
  }

  // What the HAL reports: joints, the last physics step's applied torque (+ Gaussian
  // noise), the stamp.
  hal::RobotState State(std::mt19937* rng = nullptr, double torque_noise = 0.0) const {
    hal::RobotState s;
    s.stamp_ns = std::llround(d_->time * 1e9);
    std::normal_distribution<double> noise(0.0, torque_noise > 0.0 ? torque_noise : 1.0);
    for (int j = 0; j < hal::kNumJoints; ++j) {
      s.q[j] = d_->qpos[7 + j];
      s.qd[j] = d_->qvel[6 + j];
      s.tau[j] = d_->actuator_force[j] + (rng != nullptr && torque_noise > 0.0 ? noise(*rng) : 0.0);
    }
    return s;
  }

  // The base state (simulator truth, what the state estimator gives in sim).
  model::BaseState Base() const {
    model::BaseState b;
    b.p_world_base = Eigen::Map<const Eigen::Vector3d>(d_->qpos);
    b.quat_world_base = Eigen::Map<const Eigen::Vector4d>(d_->qpos + 3);
    b.v_world_base = Eigen::Map<const Eigen::Vector3d>(d_->qvel);
    b.omega_base = Eigen::Map<const Eigen::Vector3d>(d_->qvel + 3);
    return b;
  }

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  std::array<int, hal::kNumLegs> foot_geom_{};
};

// Joint angles that put each foot at p_base_foot[leg] (base frame), by damped Newton
// steps of the leg's 3 x 3 Jacobian on the controller model with the base at identity.
inline model::Vector12 LegIk(const model::RobotModel& model, model::RobotData& data,
                             const std::array<Eigen::Vector3d, hal::kNumLegs>& p_base_foot, model::Vector12 q) {
  const model::BaseState origin;
  model::Matrix3x18 J;
  for (int it = 0; it < 20; ++it) {
    model::SetState(model, data, origin, q, model::Vector12::Zero());
    double worst = 0.0;
    for (int leg = 0; leg < hal::kNumLegs; ++leg) {
      const Eigen::Vector3d e = p_base_foot[leg] - model::FootPosition(model, data, leg);
      worst = std::max(worst, e.norm());
      model::FootJacobian(model, data, leg, J);
      const Eigen::Matrix3d Jl = J.block<3, 3>(0, 6 + 3 * leg);
      q.segment<3>(3 * leg) +=
          (Jl.transpose() * Jl + 1e-8 * Eigen::Matrix3d::Identity()).ldlt().solve(Jl.transpose() * e);
    }
    if (worst < 1e-9) break;
  }
  return q;
}

inline double SmoothStep(double t, double t0, double t1) {
  const double s = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

}  // namespace stride::estimation::testing_util
