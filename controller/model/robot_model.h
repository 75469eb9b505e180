// The controller's own rigid-body model of the robot, on MuJoCo's model functions
// (kinematics, mass matrix, bias forces, Jacobians). It loads models/anymal/anymal.xml
// alone (no terrain) and never simulates the world.
//
// Model/Data split: RobotModel is immutable after construction; RobotData is the
// workspace, allocated once. Functions that take RobotData do not allocate.
// Generalized coordinates follow MuJoCo: qpos = [p_world_base (3), quat_world_base
// (w x y z), joints (12, HAL order)], qvel = [v_world_base (3), omega_base (3, base
// frame), joint rates (12)].
#pragma once

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "hal/robot_types.h"

namespace stride::model {

inline constexpr int kNv = 18;
inline constexpr int kNq = 19;

using Vector18 = Eigen::Matrix<double, kNv, 1>;
using Vector12 = Eigen::Matrix<double, hal::kNumJoints, 1>;
using Matrix3x18 = Eigen::Matrix<double, 3, kNv>;

class RobotModel {
 public:
  // Throws std::runtime_error naming the file if it cannot be loaded or lacks a
  // joint, foot or keyframe the controller needs.
  explicit RobotModel(const std::string& mjcf_path);
  ~RobotModel();
  RobotModel(const RobotModel&) = delete;
  RobotModel& operator=(const RobotModel&) = delete;

  const mjModel* mj() const { return model_; }
  double total_mass() const { return total_mass_; }
  // Joint positions of a keyframe, HAL order. Throws for an unknown name.
  Vector12 KeyframeJoints(const std::string& name) const;
  // Base height of a keyframe (its qpos z).
  double KeyframeBaseHeight(const std::string& name) const;
  // Names of the model's keyframes.
  std::vector<std::string> KeyframeNames() const;
  // |torque| the drives can give [N m]: the smallest bound of the actuators' ctrlrange
  // (infinite when no actuator is limited).
  double DriveTorqueLimit() const;
  int foot_site(int leg) const { return foot_site_[leg]; }
  int base_body() const { return base_body_; }
  int haa_joint(int leg) const { return haa_joint_[leg]; }
  int hfe_joint(int leg) const { return hfe_joint_[leg]; }
  int hip_body(int leg) const { return hip_body_[leg]; }
  int thigh_body(int leg) const { return thigh_body_[leg]; }
  int shank_body(int leg) const { return shank_body_[leg]; }

 private:
  mjModel* model_ = nullptr;
  double total_mass_ = 0.0;
  int base_body_ = -1;
  std::array<int, hal::kNumLegs> foot_site_{};
  std::array<int, hal::kNumLegs> haa_joint_{};
  std::array<int, hal::kNumLegs> hfe_joint_{};
  std::array<int, hal::kNumLegs> hip_body_{};    // <leg>_hip: its origin is the HAA joint
  std::array<int, hal::kNumLegs> thigh_body_{};  // <leg>_thigh: its origin is the HFE joint
  std::array<int, hal::kNumLegs> shank_body_{};  // <leg>_shank: its origin is the KFE joint
};

struct BaseState {
  Eigen::Vector3d p_world_base = Eigen::Vector3d::Zero();
  Eigen::Vector4d quat_world_base = Eigen::Vector4d(1, 0, 0, 0);  // w x y z
  Eigen::Vector3d v_world_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_base = Eigen::Vector3d::Zero();  // base frame
};

class RobotData {
 public:
  explicit RobotData(const RobotModel& model);
  ~RobotData();
  RobotData(const RobotData&) = delete;
  RobotData& operator=(const RobotData&) = delete;

  mjData* mj() const { return data_; }

 private:
  mjData* data_ = nullptr;
};

// Writes qpos/qvel from the base state and the joint readings and runs forward
// kinematics and the composite-inertia quantities (mj_kinematics, mj_comPos).
void SetState(const RobotModel& model, RobotData& data, const BaseState& base, const Vector12& q, const Vector12& qd);

// Position of a foot (sphere centre) in the world frame; needs SetState first.
Eigen::Vector3d FootPosition(const RobotModel& model, const RobotData& data, int leg);

// Centre of the leg's HFE joint axis in the world frame (the "hip" of the foothold and
// kinematic constraints); needs SetState first.
Eigen::Vector3d HipPosition(const RobotModel& model, const RobotData& data, int leg);
// World-frame origin of the hip body: the HAA joint centre; needs SetState first.
Eigen::Vector3d HaaPosition(const RobotModel& model, const RobotData& data, int leg);
// Centre of the leg's reach sphere in the world frame: the point of the HAA joint axis level
// with the HFE joint (the HAA centre moved along its axis by the HAA->HFE offset); the "hip"
// of the motion optimizer's kinematic constraint (eq 4.22). The HFE->foot distance depends on
// the knee angle alone, and for a leg whose HFE and KFE axes are parallel and normal to the
// HAA axis (ANYmal), |foot - centre|^2 = |foot - HFE|^2 + k with a constant k (the squared
// perpendicular HAA->HFE offset plus twice it times the HFE->foot offset along the HFE axis;
// 0.026 m^2 for ANYmal), so a bound on the distance to this centre bounds the knee's
// extension exactly, whatever the HAA and HFE angles. Needs SetState first.
Eigen::Vector3d ReachCentre(const RobotModel& model, const RobotData& data, int leg);
// World-frame origins of the thigh and shank bodies (the HFE and KFE joint centres of
// the model); need SetState first.
Eigen::Vector3d ThighOrigin(const RobotModel& model, const RobotData& data, int leg);
Eigen::Vector3d ShankOrigin(const RobotModel& model, const RobotData& data, int leg);
// Radius of the foot spheres (geom <leg>_foot; the LF one) [m]: foot centres are this far
// above the terrain surface.
double FootRadius(const RobotModel& model);
// Centre of mass of the whole robot in the world frame; needs SetState first.
Eigen::Vector3d CenterOfMass(const RobotModel& model, const RobotData& data);
// Translational Jacobian of a foot centre (world frame, 3 x 18); needs SetState first.
void FootJacobian(const RobotModel& model, RobotData& data, int leg, Matrix3x18& jacobian);

// Generalized gravity forces G(q) (18), such that M qdd + G = S^T tau + J^T f at rest.
void GravityForces(const RobotModel& model, RobotData& data, Vector18& gravity);

// Joint torques that hold the current configuration at rest with every foot in
// `contact` on the ground: G = S^T tau + J_c^T f, with the contact forces f of
// minimum norm that balance the base wrench. Needs SetState first.
Vector12 GravityCompensationTorques(const RobotModel& model, RobotData& data,
                                    const std::array<bool, hal::kNumLegs>& contact);

}  // namespace stride::model
