// The exact IMU values the sensor models start from: MuJoCo's accelerometer and gyro at
// the robot's `imu` site (off the base origin), checked against an independent
// finite difference of the site's velocity on a rotating, accelerating base; and the
// sensors wired into SimWorld (ideal = exact, realistic = noisy, late, truth untouched).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>

#include "hal/state_bits.h"
#include "sim/sim_world.h"
#include "terrain_scenes/scene_generator.h"
#include "test_support/test_paths.h"

namespace stride::sim {
namespace {

std::string FlatScene() {
  scenes::SceneParams p;
  p.type = scenes::TerrainType::kFlat;
  return scenes::WriteScene(p, testing::ScratchDir(), testing::SourcePath("models/anymal/anymal.xml"));
}

// world-frame linear velocity of a site at (qpos, qvel), from MuJoCo's kinematics
void SiteVelocity(const mjModel* m, mjData* d, int site, double v[3]) {
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_comVel(m, d);
  mjtNum res[6];
  mj_objectVelocity(m, d, mjOBJ_SITE, site, res, 0);
  for (int i = 0; i < 3; ++i) v[i] = res[3 + i];
}

TEST(ImuSite, AccelerometerIsTheSpecificForceOfTheOffsetSiteOnARotatingBase) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(FlatScene().c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  mjData* d = mj_makeData(m);
  const int site = mj_name2id(m, mjOBJ_SITE, "imu");
  ASSERT_GE(site, 0);
  // the IMU sits off the base origin (anymal_facts.md: (0.2488, 0.00835, 0.04628))
  EXPECT_GT(mju_norm3(m->site_pos + 3 * site), 0.25);
  // floating high above the ground, tumbling: no contacts, large angular velocity, joints swinging
  mj_resetDataKeyframe(m, d, mj_name2id(m, mjOBJ_KEY, "stand"));
  d->qpos[2] = 3.0;
  const double quat[4] = {0.9, 0.2, -0.3, 0.25};
  for (int i = 0; i < 4; ++i) d->qpos[3 + i] = quat[i] / mju_norm(quat, 4);
  const double qvel_base[6] = {0.4, -0.3, 0.6, 2.0, -3.0, 4.0};  // world linear, body angular
  for (int i = 0; i < 6; ++i) d->qvel[i] = qvel_base[i];
  for (int i = 6; i < m->nv; ++i) d->qvel[i] = 0.5 * std::sin(i);
  for (int i = 0; i < m->nu; ++i) d->ctrl[i] = 10.0 * std::cos(i);  // joint torques: base angular acceleration
  mj_forward(m, d);
  ASSERT_EQ(d->ncon, 0);
  const int acc = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, "imu_acc")];
  const int gyro = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, "imu_gyro")];
  double f_sensor[3], w_sensor[3], R[9];
  for (int i = 0; i < 3; ++i) {
    f_sensor[i] = d->sensordata[acc + i];
    w_sensor[i] = d->sensordata[gyro + i];
  }
  for (int i = 0; i < 9; ++i) R[i] = d->site_xmat[9 * site + i];
  ASSERT_GT(mju_norm(d->qacc + 3, 3), 1.0);  // the base does accelerate angularly
  // central difference along the trajectory: qpos +- eps qvel (on the manifold), qvel +- eps qacc
  const int nq = m->nq, nv = m->nv;
  std::vector<double> qpos0(d->qpos, d->qpos + nq), qvel0(d->qvel, d->qvel + nv), qacc0(d->qacc, d->qacc + nv);
  const double eps = 1e-6;
  double vp[3], vm[3];
  for (int sgn : {1, -1}) {
    std::copy(qpos0.begin(), qpos0.end(), d->qpos);
    mj_integratePos(m, d->qpos, qvel0.data(), sgn * eps);
    for (int i = 0; i < nv; ++i) d->qvel[i] = qvel0[i] + sgn * eps * qacc0[i];
    SiteVelocity(m, d, site, sgn > 0 ? vp : vm);
  }
  double f_world[3], f_fd[3];
  for (int i = 0; i < 3; ++i) f_world[i] = (vp[i] - vm[i]) / (2 * eps) - m->opt.gravity[i];
  mju_mulMatTVec(f_fd, R, f_world, 3, 3);  // into the site frame
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(f_sensor[i], f_fd[i], 2e-5) << "axis " << i;
  // the gyro: the base's angular velocity (body frame) rotated into the site frame (aligned here)
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(w_sensor[i], qvel_base[3 + i], 1e-9);
  // and an accelerometer at the base origin would read something else: the lever arm matters
  std::copy(qpos0.begin(), qpos0.end(), d->qpos);
  std::copy(qvel0.begin(), qvel0.end(), d->qvel);
  const int base = mj_name2id(m, mjOBJ_BODY, "base");
  double a_origin_world[3];
  for (int i = 0; i < 3; ++i) a_origin_world[i] = qacc0[i] - m->opt.gravity[i];  // free joint: origin's world acc
  double f_origin[3];
  mju_mulMatTVec(f_origin, d->xmat + 9 * base, a_origin_world, 3, 3);
  double diff[3];
  mju_sub3(diff, f_origin, f_sensor);
  EXPECT_GT(mju_norm3(diff), 1.0);
  mj_deleteData(d);
  mj_deleteModel(m);
}

// The IMU's output is the mean over the control period (an integrating IMU's
// delta-velocity): through a touch-down, R f + g integrates to the IMU site's velocity
// change over each period (MuJoCo's own kinematics), while the point sample MuJoCo's
// sensor gives at one physics step would be off by the impact spike (four steps' worth or
// none; the EKF drifted 4.5 cm and 5 deg climbing stairs on it).
TEST(SimWorldSensors, AccelerometerIntegratesToTheSiteVelocityChangeThroughATouchdown) {
  SimWorld world(FlatScene(), WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  const mjModel* m = world.model();
  mjData* d = world.data();
  d->qpos[2] += 0.04;  // dropped from 4 cm: the feet hit the ground after about 90 ms
  mj_forward(m, d);
  const int site = mj_name2id(m, mjOBJ_SITE, "imu");
  const int acc = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, "imu_acc")];
  mjData* scratch = mj_makeData(m);
  const auto site_velocity = [&](double v[3]) {
    mj_copyData(scratch, m, d);
    SiteVelocity(m, scratch, site, v);
  };
  const hal::JointCommand damp = hal::MakeDampingCommand(1, 1, 2.0);
  const double period = WorldOptions{}.control_period_s;
  double max_dvdt = 0.0, max_err_mean = 0.0, max_err_point = 0.0;
  double v0[3];
  site_velocity(v0);
  for (int k = 0; k < 120; ++k) {
    ASSERT_EQ(world.Step(damp, world.time()), StepStatus::kOk);
    double v1[3];
    site_velocity(v1);
    hal::RobotState state;
    world.FillMeasuredState(state);
    const double* R = d->site_xmat + 9 * site;  // IMU frame -> world at the period's end
    double f_mean[3], f_point[3], point[3];
    for (int i = 0; i < 3; ++i) point[i] = d->sensordata[acc + i];
    mju_mulMatVec(f_mean, R, state.imu.accel_imu.data(), 3, 3);
    mju_mulMatVec(f_point, R, point, 3, 3);
    double e_mean = 0.0, e_point = 0.0, dvdt = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double a = (v1[i] - v0[i]) / period;
      dvdt = std::max(dvdt, std::abs(a));
      e_mean = std::max(e_mean, std::abs(f_mean[i] + m->opt.gravity[i] - a));
      e_point = std::max(e_point, std::abs(f_point[i] + m->opt.gravity[i] - a));
    }
    max_dvdt = std::max(max_dvdt, dvdt);
    max_err_mean = std::max(max_err_mean, e_mean);
    max_err_point = std::max(max_err_point, e_point);
    std::copy(v1, v1 + 3, v0);
  }
  // measured: |dv/dt| up to 20 m/s^2 at the impact; the mean is within 0.24 m/s^2 of it
  // (the IMU frame turns a little inside a period), the point sample 18.6 m/s^2 off
  EXPECT_GT(max_dvdt, 10.0);
  EXPECT_LT(max_err_mean, 0.5);
  EXPECT_GT(max_err_point, 5.0);
  mj_deleteData(scratch);
}

TEST(SimWorldSensors, IdealMeasuredStateIsTheExactState) {
  SimWorld world(FlatScene(), WorldOptions{});
  world.SetInitialPose(scenario::InitialPose{});
  const hal::JointCommand damp = hal::MakeDampingCommand(1, 1, 2.0);
  for (int k = 0; k < 50; ++k) {
    ASSERT_EQ(world.Step(damp, world.time()), StepStatus::kOk);
    hal::RobotState exact, measured;
    world.FillState(exact);
    world.FillMeasuredState(measured);
    ASSERT_TRUE(hal::SameBits(exact, measured)) << k;
  }
}

TEST(SimWorldSensors, RealisticStateIsLateNoisyAndKeepsTheTruth) {
  WorldOptions o;
  o.sensors.model = scenario::SensorModel::kRealistic;
  o.sensors.joint_latency_s = 0.0025;  // one control period: 4 physics steps
  o.sensors.imu.latency_s = 0.003125;  // 5 steps, MuJoCo's sensordata lags 1: one period too
  o.sensor_seed = 3;
  SimWorld world(FlatScene(), o);
  world.SetInitialPose(scenario::InitialPose{});
  const hal::JointCommand damp = hal::MakeDampingCommand(1, 1, 2.0);
  hal::RobotState previous;
  world.FillState(previous);
  double max_q_err = 0.0, max_q_motion = 0.0, gyro_err2 = 0.0;
  int n = 0;
  for (int k = 0; k < 400; ++k) {
    ASSERT_EQ(world.Step(damp, world.time()), StepStatus::kOk);
    hal::RobotState exact, measured;
    world.FillState(exact);
    world.FillMeasuredState(measured);
    ASSERT_TRUE(hal::SameBits(exact.truth, measured.truth));
    // the readings and their stamp are those of one period ago
    EXPECT_EQ(measured.stamp_ns, previous.stamp_ns);
    for (int j = 0; j < hal::kNumJoints; ++j) {
      max_q_err = std::max(max_q_err, std::abs(measured.q[j] - previous.q[j]));
      max_q_motion = std::max(max_q_motion, std::abs(exact.q[j] - previous.q[j]));
    }
    for (int i = 0; i < 3; ++i) {
      gyro_err2 += std::pow(measured.imu.gyro_imu[i] - previous.imu.gyro_imu[i], 2);
      ++n;
    }
    previous = exact;
  }
  // encoders: 2.4e-5 rad noise and 2.4e-5 rad steps: within 5 sigma of the late reading,
  // while the collapsing robot's joints move far more than that in one period
  EXPECT_GT(max_q_err, 0.0);
  EXPECT_LT(max_q_err, 1.5e-4);
  EXPECT_GT(max_q_motion, 1e-3);
  // gyro: turn-on bias (1 sigma 2.9e-3 rad/s) and white noise (3.5e-3 rad/s at 400 Hz)
  const double rms = std::sqrt(gyro_err2 / n);
  EXPECT_GT(rms, 2e-3);
  EXPECT_LT(rms, 2e-2);
}

}  // namespace
}  // namespace stride::sim
