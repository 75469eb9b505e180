// Shared fixtures of the WBC tests: the robot model, a standing state, a floor scene
// that includes the robot (for MuJoCo's own forward / inverse dynamics).
#pragma once

#include <mujoco/mujoco.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "model/robot_model.h"
#include "test_support/test_paths.h"

namespace stride::wbc::testing_util {

inline std::string RobotPath() { return std::string(STRIDE_SOURCE_DIR) + "/models/anymal/anymal.xml"; }

struct State {
  model::BaseState base;
  model::Vector12 q = model::Vector12::Zero();
  model::Vector12 qd = model::Vector12::Zero();
};

inline State StandingState(const model::RobotModel& model) {
  State s;
  s.base.p_world_base = {0.0, 0.0, model.KeyframeBaseHeight("stand")};
  s.q = model.KeyframeJoints("stand");
  return s;
}

// The standing pose perturbed: base pose, joint angles and all velocities (seeded).
inline State PerturbedState(const model::RobotModel& model, unsigned seed, double velocity_scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  State s = StandingState(model);
  s.base.p_world_base += 0.02 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  s.base.quat_world_base = Eigen::Vector4d(1.0, 0.05 * u(rng), 0.05 * u(rng), 0.1 * u(rng)).normalized();
  for (int j = 0; j < 12; ++j) s.q[j] += 0.1 * u(rng);
  s.base.v_world_base = velocity_scale * Eigen::Vector3d(u(rng), u(rng), 0.3 * u(rng));
  s.base.omega_base = velocity_scale * Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (int j = 0; j < 12; ++j) s.qd[j] = 3.0 * velocity_scale * u(rng);
  return s;
}

// Floor scene in the test's scratch folder; the include path is relative to it.
inline std::string WriteFloorScene() {
  const std::string dir = stride::testing::ScratchDir();
  const std::string include = std::filesystem::relative(RobotPath(), dir).string();
  const std::string path = dir + "/wbc_floor.xml";
  std::ofstream(path) << "<mujoco><include file=\"" << include << "\"/><worldbody>"
                      << "<geom name=\"floor\" type=\"plane\" size=\"5 5 0.1\" contype=\"0\" "
                      << "conaffinity=\"1\"/></worldbody></mujoco>";
  return path;
}

// A loaded MuJoCo model + data of the floor scene (owned, freed on destruction).
class Scene {
 public:
  Scene() {
    char error[1000] = "";
    m_ = mj_loadXML(WriteFloorScene().c_str(), nullptr, error, sizeof(error));
    if (!m_) throw std::runtime_error(std::string("scene: ") + error);
    d_ = mj_makeData(m_);
  }
  ~Scene() {
    mj_deleteData(d_);
    mj_deleteModel(m_);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  mjModel* m() { return m_; }
  mjData* d() { return d_; }
  void SetState(const State& s) {
    Eigen::Map<Eigen::Vector3d>(d_->qpos) = s.base.p_world_base;
    Eigen::Map<Eigen::Vector4d>(d_->qpos + 3) = s.base.quat_world_base.normalized();
    Eigen::Map<model::Vector12>(d_->qpos + 7) = s.q;
    Eigen::Map<Eigen::Vector3d>(d_->qvel) = s.base.v_world_base;
    Eigen::Map<Eigen::Vector3d>(d_->qvel + 3) = s.base.omega_base;
    Eigen::Map<model::Vector12>(d_->qvel + 6) = s.qd;
  }

 private:
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
};

}  // namespace stride::wbc::testing_util
