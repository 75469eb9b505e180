// The simulated world of stride-sim: a terrain scene with the robot, its drives
// and its sensors, advanced one control period at a time.
//
// Step: for each of `substeps` physics steps, every drive computes its torque from
// the latest command (drive_model.h) and MuJoCo integrates. Instability (MuJoCo's
// own warnings: bad qacc, constraint/contact overflow, or a non-finite state) is
// reported as a failure, never silently reset.
//
// The drive torque acts on its joint as an applied generalised force (qfrc_applied);
// MuJoCo's actuation is disabled, so whatever actuators the robot file defines (the
// controller's motors, or a third-party file's position servos) add nothing: any robot
// MJCF with the joint, foot, base and IMU names of models/anymal can be simulated.
// Perturbations (scenarios/parser/perturbation_options.h): the model's are applied at
// load (model_perturbation.h); the drive strength scales DriveParams::torque_limit; a
// command latency of k ticks makes Step apply the command given k Steps earlier (it
// reaches the drives k periods late: its age counts from then), and before that the
// damping command the drives hold at start.
#pragma once

#include <mujoco/mujoco.h>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "hal/robot_types.h"
#include "scenarios/parser/scenario.h"
#include "sim/drive_model.h"
#include "sim/sensors/sensor_suite.h"

namespace stride::sim {

struct WorldOptions {
  double control_period_s = 0.0025;
  int physics_substeps = 4;
  DriveParams drive;
  std::vector<scenario::Push> pushes;
  std::optional<scenario::KinematicBaseMotion> kinematic_base;
  scenario::SensorOptions sensors;              // ideal (default): the state carries MuJoCo's exact values
  scenario::PerturbationOptions perturbations;  // none by default
  std::uint64_t sensor_seed = 1;                // the scenario seed (sensors/random_stream.h)
};

enum class StepStatus { kOk, kUnstable };

class SimWorld {
 public:
  // Loads the scene; throws std::runtime_error with MuJoCo's message on failure.
  SimWorld(const std::string& scene_path, const WorldOptions& options);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // Keyframe joints, base at `position`/`yaw`, lowered so the feet rest on the terrain
  // below them. Throws for an unknown keyframe.
  void SetInitialPose(const scenario::InitialPose& pose);

  // One control period with `command`; `command_received_s` is the simulated time the
  // command arrived (drives judge its age from it). With a command latency the drives get
  // the command of an earlier Step instead (see above).
  StepStatus Step(const hal::JointCommand& command, double command_received_s);

  // The exact values (joints, IMU at the `imu` site) and the ground truth: for the log.
  // The exact joint torque is each drive's torque averaged over the physics substeps of
  // the last Step (the drive recomputes its PD torque every substep, so the torque varies
  // inside a control period; the change of momentum over the period, which the contact
  // estimator compares against, is driven by the mean). The IMU's gyro and accelerometer
  // are likewise the means over the last Step's substeps (an integrating IMU: its
  // delta-angle and delta-velocity over the period, so a one-substep touch-down spike
  // enters the velocity once, as it does in MuJoCo's); its attitude is the newest.
  // Before the first Step: the current values.
  void FillState(hal::RobotState& state) const;
  // What the robot reports: FillState, then the sensor models (sim/sensors/sensor_suite.h;
  // with ideal sensors identical to FillState). Draws noise: call once per published state.
  void FillMeasuredState(hal::RobotState& state);
  double time() const { return data_->time; }
  // While a geom of the robot other than a foot touches the terrain: the MuJoCo body id
  // of the first such geom (> 0), else 0.
  int BodyContact() const;
  int WatchdogJoints() const;  // joints in watchdog damping during the last step
  const std::string& failure() const { return failure_; }
  const mjModel* model() const { return model_; }
  // for sensor set-up that adjusts camera parameters before the run
  mjModel* mutable_model() { return model_; }
  mjData* data() const { return data_; }

 private:
  bool IsRobotGeom(int geom) const;
  void ApplyPushes();
  void ApplyKinematicBase();
  sensors::SensorTruth SensorSample() const;

  WorldOptions options_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  int base_body_ = -1;
  std::array<int, hal::kNumJoints> qpos_adr_{}, dof_adr_{};
  std::array<int, hal::kNumLegs> foot_geom_{};
  int imu_acc_adr_ = -1, imu_gyro_adr_ = -1, imu_quat_adr_ = -1;
  std::array<hal::DriveStatus, hal::kNumJoints> drive_status_{};
  // [N m] each drive's torque averaged over the physics substeps of the last Step (the
  // measured torque: the momentum change over a control period is its integral)
  std::array<double, hal::kNumJoints> tau_period_mean_{};
  std::array<double, hal::kNumJoints> tau_applied_{};  // [N m] the drives' torque of the last physics step
  // the IMU's rate and specific force averaged over the physics substeps of the last Step
  // (an integrating IMU's output: delta-angle and delta-velocity over its output period)
  std::array<double, 3> gyro_period_mean_{}, accel_period_mean_{};
  // commands in flight (latency): a ring of the last command_latency_ticks + 1 Steps' inputs
  struct TimedCommand {
    hal::JointCommand command;
    double received_s = 0.0;
  };
  std::array<TimedCommand, 3> in_flight_{};
  std::uint64_t steps_ = 0;
  bool stepped_ = false;
  std::string failure_;
  std::array<double, 7> initial_base_pose_{};
  sensors::SensorSuite sensors_;
};

}  // namespace stride::sim
