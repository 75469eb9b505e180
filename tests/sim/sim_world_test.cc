// The simulated world: placement on the terrain, drive torques reaching MuJoCo, and
// instability reported as a failure instead of MuJoCo's silent reset.
#include "sim/sim_world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"

namespace stride::sim {
namespace {

std::string Scene(scenes::TerrainType type) {
  scenes::SceneParams p;
  p.type = type;
  p.step = {0.2, 0.0, 3.0, 2.0};  // the robot stands on the block (edge at x = 0, block ahead)
  return scenes::WriteScene(p, testing::ScratchDir(), testing::SourcePath("models/anymal/anymal.xml"));
}

TEST(SimWorld, InitialPosePutsTheFeetOnTheTerrain) {
  SimWorld world(Scene(scenes::TerrainType::kFlat), WorldOptions{});
  scenario::InitialPose pose;
  pose.position = {0.3, -0.2};
  pose.yaw_deg = 30.0;
  world.SetInitialPose(pose);
  const mjData* d = world.data();
  EXPECT_NEAR(d->qpos[0], 0.3, 1e-12);
  // 0.55877 m: the stand keyframe's exact feet-on-ground height, plus the 1 mm clearance
  EXPECT_NEAR(d->qpos[2], 0.55877 + 0.001, 2e-5);
  EXPECT_NEAR(2 * std::atan2(d->qpos[6], d->qpos[3]), 30.0 * M_PI / 180.0, 1e-9);
}

TEST(SimWorld, InitialPoseOnARaisedBlockLiftsTheBase) {
  SimWorld world(Scene(scenes::TerrainType::kStep), WorldOptions{});
  scenario::InitialPose pose;
  pose.position = {1.0, 0.0};  // all feet on the 0.2 m block
  world.SetInitialPose(pose);
  EXPECT_NEAR(world.data()->qpos[2], 0.2 + 0.55877 + 0.001, 2e-5);
}

TEST(SimWorld, DriveTorquesReachTheJoints) {
  SimWorld world(Scene(scenes::TerrainType::kFlat), WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.tau_ff[2] = 7.5;  // only a feed-forward on LF_KFE
  ASSERT_EQ(world.Step(c, world.time()), StepStatus::kOk);
  hal::RobotState s;
  world.FillState(s);
  EXPECT_NEAR(s.tau[2], 7.5, 1e-9);
  EXPECT_NEAR(s.tau[5], 0.0, 1e-9);
  EXPECT_EQ(s.truth.valid, 1);
  EXPECT_NEAR(s.stamp_ns, 2500000, 1);
}

// The same motion stepped as one period of 4 substeps and as 4 periods of 1 substep:
// the measured torque of the first is the mean of the 4 torques of the second.
TEST(SimWorld, MeasuredTorqueIsTheMeanOverTheControlPeriod) {
  WorldOptions four;
  WorldOptions one;
  one.control_period_s = four.control_period_s / four.physics_substeps;
  one.physics_substeps = 1;
  SimWorld a(Scene(scenes::TerrainType::kFlat), four);
  SimWorld b(Scene(scenes::TerrainType::kFlat), one);
  a.SetInitialPose(scenario::InitialPose{});
  b.SetInitialPose(scenario::InitialPose{});
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.kp.fill(300.0);
  c.kd.fill(5.0);
  for (int j = 0; j < hal::kNumJoints; ++j)
    c.q_des[j] = a.data()->qpos[7 + j] + 0.3;  // a step: the torque changes fast
  const double received = a.time();
  ASSERT_EQ(a.Step(c, received), StepStatus::kOk);
  std::array<double, hal::kNumJoints> mean{};
  hal::RobotState s;
  for (int k = 0; k < four.physics_substeps; ++k) {
    ASSERT_EQ(b.Step(c, received), StepStatus::kOk);
    b.FillState(s);
    for (int j = 0; j < hal::kNumJoints; ++j) mean[j] += s.tau[j] / four.physics_substeps;
  }
  const double last_substep_kfe = s.tau[2];
  a.FillState(s);
  for (int j = 0; j < hal::kNumJoints; ++j) EXPECT_NEAR(s.tau[j], mean[j], 1e-9) << "joint " << j;
  EXPECT_GT(std::abs(last_substep_kfe - s.tau[2]), 0.5) << "the torque did not vary inside the period";
}

TEST(SimWorld, AnUnknownDriveModeDampsThatJointAndReportsIt) {
  SimWorld world(Scene(scenes::TerrainType::kFlat), WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.tau_ff.fill(7.5);
  c.mode[2] = static_cast<hal::DriveMode>(42);
  ASSERT_EQ(world.Step(c, world.time()), StepStatus::kOk);
  hal::RobotState s;
  world.FillState(s);
  EXPECT_EQ(s.drive_status[2], hal::DriveStatus::kCommandRejected);
  EXPECT_NEAR(s.tau[2], -WorldOptions{}.drive.kd_damping * s.qd[2], 0.5);
  EXPECT_NE(s.tau[2], 7.5);
  EXPECT_EQ(s.drive_status[5], hal::DriveStatus::kOk);
  EXPECT_NEAR(s.tau[5], 7.5, 1e-9);
}

TEST(SimWorld, NonFiniteStateIsReportedAsInstability) {
  SimWorld world(Scene(scenes::TerrainType::kFlat), WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  world.data()->qvel[8] = NAN;
  const auto command = hal::MakeDampingCommand(1, 1, 2.0);
  EXPECT_EQ(world.Step(command, world.time()), StepStatus::kUnstable);
  EXPECT_NE(world.failure().find("t = "), std::string::npos) << world.failure();
}

TEST(SimWorld, HugeVelocityIsReportedAsInstability) {
  SimWorld world(Scene(scenes::TerrainType::kFlat), WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  world.data()->qvel[7] = 1e12;  // MuJoCo flags the acceleration / velocity as bad
  const auto command = hal::MakeDampingCommand(1, 1, 2.0);
  StepStatus status = StepStatus::kOk;
  for (int i = 0; i < 10 && status == StepStatus::kOk; ++i) status = world.Step(command, world.time());
  EXPECT_EQ(status, StepStatus::kUnstable);
}

// The drive torque acts as an applied joint force with MuJoCo's actuation off: the
// motion is bit for bit what the file's gear-1 motor with that torque as its control gives.
TEST(SimWorld, TheDriveTorqueMovesTheRobotAsTheModelsMotorWould) {
  const std::string scene = Scene(scenes::TerrainType::kFlat);
  SimWorld world(scene, WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  char error[1000] = "";
  mjModel* m = mj_loadXML(scene.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  m->opt.timestep = world.model()->opt.timestep;
  mjData* d = mj_makeData(m);
  mj_copyData(d, m, world.data());
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  for (int j = 0; j < hal::kNumJoints; ++j) c.tau_ff[j] = 3.0 * (j % 3) - 2.0;
  for (int period = 0; period < 5; ++period) {
    ASSERT_EQ(world.Step(c, world.time()), StepStatus::kOk);
    for (int s = 0; s < WorldOptions{}.physics_substeps; ++s) {
      for (int j = 0; j < hal::kNumJoints; ++j)
        d->ctrl[mj_name2id(m, mjOBJ_ACTUATOR, hal::kJointNames[j])] = c.tau_ff[j];
      mj_step(m, d);
    }
  }
  for (int i = 0; i < m->nq; ++i) EXPECT_EQ(world.data()->qpos[i], d->qpos[i]) << i;
  EXPECT_EQ(world.data()->qfrc_actuator[7], 0.0) << "the file's motors are off";
  mj_deleteData(d);
  mj_deleteModel(m);
}

// drive strength: the torque limit times torque_limit_scale
TEST(SimWorld, TorqueLimitScaleWeakensTheDrives) {
  WorldOptions o;
  o.perturbations.torque_limit_scale = 0.5;
  SimWorld world(Scene(scenes::TerrainType::kFlat), o);
  world.SetInitialPose(scenario::InitialPose{});
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.tau_ff.fill(70.0);  // within the nominal 80 N m, beyond half of it
  c.tau_ff[4] = -70.0;
  ASSERT_EQ(world.Step(c, world.time()), StepStatus::kOk);
  hal::RobotState s;
  world.FillState(s);
  EXPECT_NEAR(s.tau[0], 40.0, 1e-12);
  EXPECT_NEAR(s.tau[4], -40.0, 1e-12);
  EXPECT_EQ(s.drive_status[0], hal::DriveStatus::kTorqueLimited);
  EXPECT_EQ(world.data()->qfrc_applied[world.model()->jnt_dofadr[mj_name2id(world.model(), mjOBJ_JOINT, "LF_HAA")]],
            40.0);
}

// latency: with k ticks the drives apply the command of k Steps earlier (before that the
// start's damping), without a watchdog trip (the command's age counts from its late arrival)
TEST(SimWorld, CommandLatencyDelaysTheTorqueByWholeTicks) {
  for (const int ticks : {0, 1, 2}) {
    WorldOptions o;
    o.perturbations.command_latency_ticks = ticks;
    SimWorld world(Scene(scenes::TerrainType::kFlat), o);
    world.SetInitialPose(scenario::InitialPose{});
    hal::RobotState s;
    for (int k = 0; k < 6; ++k) {
      hal::JointCommand c;
      c.sequence = k + 1;
      c.mode.fill(hal::DriveMode::kPdTorque);
      c.tau_ff.fill(10.0 + k);  // the command of Step k gives 10 + k N m
      ASSERT_EQ(world.Step(c, world.time()), StepStatus::kOk);
      world.FillState(s);
      if (k >= ticks) {
        EXPECT_NEAR(s.tau[3], 10.0 + k - ticks, 1e-12) << "latency " << ticks << ", step " << k;
        EXPECT_EQ(s.drive_status[3], hal::DriveStatus::kOk) << "latency " << ticks << ", step " << k;
      } else {
        // still the damping the drives start with: -kd qd, not a commanded torque
        EXPECT_NEAR(s.tau[3], -o.drive.kd_damping * s.qd[3], 0.05) << "latency " << ticks << ", step " << k;
        EXPECT_LT(std::abs(s.tau[3]), 5.0);
      }
    }
  }
}

// a robot file of the simulator's own (model mismatch) with other actuators (position
// servos): they add nothing, the joints get the drive model's torque
TEST(SimWorld, ARobotFileWithOtherActuatorsGetsTheDriveModel) {
  scenes::SceneParams flat;
  const std::string scene =
      scenes::WriteScene(flat, testing::ScratchDir(), testing::SourcePath("models/anymal/anymal_perturbed.xml"));
  SimWorld world(scene, WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  const mjModel* m = world.model();
  EXPECT_NEAR(m->body_mass[mj_name2id(m, mjOBJ_BODY, "base")], 28.48, 1e-12);
  ASSERT_GE(mj_name2id(m, mjOBJ_ACTUATOR, "LF_KFE_servo"), 0);
  EXPECT_LT(mj_name2id(m, mjOBJ_ACTUATOR, "LF_KFE"), 0);
  // the longer legs: the base stands higher than on anymal.xml (0.55877 + 1 mm)
  EXPECT_GT(world.data()->qpos[2], 0.55877 + 0.001 + 0.005);
  hal::JointCommand c;
  c.mode.fill(hal::DriveMode::kPdTorque);
  c.tau_ff.fill(5.0);
  ASSERT_EQ(world.Step(c, world.time()), StepStatus::kOk);
  hal::RobotState s;
  world.FillState(s);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const int dof = m->jnt_dofadr[mj_name2id(m, mjOBJ_JOINT, hal::kJointNames[j])];
    EXPECT_EQ(world.data()->qfrc_applied[dof], 5.0) << j;
    EXPECT_EQ(world.data()->qfrc_actuator[dof], 0.0) << j;
    EXPECT_NEAR(s.tau[j], 5.0, 1e-12) << j;
  }
}

}  // namespace
}  // namespace stride::sim
