#include "sim/sim_world.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/model_perturbation.h"

namespace stride::sim {
namespace {

int RequireId(const mjModel* m, mjtObj type, const std::string& name) {
  const int id = mj_name2id(m, type, name.c_str());
  if (id < 0) throw std::runtime_error("scene model has no " + name);
  return id;
}

int SensorAdr(const mjModel* m, const char* name) { return m->sensor_adr[RequireId(m, mjOBJ_SENSOR, name)]; }

}  // namespace

SimWorld::SimWorld(const std::string& scene_path, const WorldOptions& options) : options_(options) {
  char error[1000] = "";
  model_ = mj_loadXML(scene_path.c_str(), nullptr, error, sizeof(error));
  if (!model_) throw std::runtime_error(scene_path + ": MuJoCo could not load the scene: " + error);
  model_->opt.timestep = options.control_period_s / options.physics_substeps;
  // the drive model acts through qfrc_applied: the file's own actuators are switched off
  model_->opt.disableflags |= mjDSBL_ACTUATION;
  base_body_ = RequireId(model_, mjOBJ_BODY, "base");
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const int joint = RequireId(model_, mjOBJ_JOINT, hal::kJointNames[j]);
    if (model_->jnt_type[joint] != mjJNT_HINGE) {
      throw std::runtime_error(std::string("scene model: joint ") + hal::kJointNames[j] + " is not a hinge");
    }
    qpos_adr_[j] = model_->jnt_qposadr[joint];
    dof_adr_[j] = model_->jnt_dofadr[joint];
  }
  options_.drive.torque_limit *= options_.perturbations.torque_limit_scale;
  if (options_.perturbations.any()) {
    ApplyModelPerturbations(options_.perturbations, base_body_, dof_adr_.data(), model_);
  }
  data_ = mj_makeData(model_);
  // before the first command the drives hold damping (sim_loop.cc starts with it too)
  for (auto& c : in_flight_) c.command = hal::MakeDampingCommand(0, 0, options_.drive.kd_damping);
  for (int l = 0; l < hal::kNumLegs; ++l) {
    foot_geom_[l] = RequireId(model_, mjOBJ_GEOM, std::string(hal::kLegNames[l]) + "_foot");
  }
  imu_acc_adr_ = SensorAdr(model_, "imu_acc");
  imu_gyro_adr_ = SensorAdr(model_, "imu_gyro");
  imu_quat_adr_ = SensorAdr(model_, "imu_quat");
  // MuJoCo's sensordata after mj_step belongs to the state before the step: one step older
  sensors_.Configure(options_.sensors, options_.sensor_seed, model_->opt.timestep, options.control_period_s, 1);
  if (options_.kinematic_base) {
    // a kinematically moved robot floats: it must not push against the terrain
    for (int g = 0; g < model_->ngeom; ++g) {
      if (IsRobotGeom(g)) model_->geom_contype[g] = 0;
    }
  }
}

SimWorld::~SimWorld() {
  mj_deleteData(data_);
  mj_deleteModel(model_);
}

void SimWorld::SetInitialPose(const scenario::InitialPose& pose) {
  const int key = mj_name2id(model_, mjOBJ_KEY, pose.keyframe.c_str());
  if (key < 0) throw std::runtime_error("unknown keyframe '" + pose.keyframe + "' in the robot model");
  mj_resetDataKeyframe(model_, data_, key);
  const double yaw = pose.yaw_deg * M_PI / 180.0;
  data_->qpos[0] = pose.position[0];
  data_->qpos[1] = pose.position[1];
  data_->qpos[3] = std::cos(0.5 * yaw);
  data_->qpos[4] = 0;
  data_->qpos[5] = 0;
  data_->qpos[6] = std::sin(0.5 * yaw);
  mju_zero(data_->qvel, model_->nv);
  mj_kinematics(model_, data_);
  // lower (or raise) the base so the lowest foot clearance over the terrain is 1 mm
  double min_clearance = 1e9;
  for (int l = 0; l < hal::kNumLegs; ++l) {
    const mjtNum* p = data_->geom_xpos + 3 * foot_geom_[l];
    const mjtNum from[3] = {p[0], p[1], p[2] + 5.0};
    const mjtNum down[3] = {0, 0, -1};
    int hit_geom = -1;
    // terrain is geom group 0, the robot group 1: the ray sees terrain only
    const mjtByte terrain_only[mjNGROUP] = {1, 0, 0, 0, 0, 0};
    const mjtNum dist = mj_ray(model_, data_, from, down, terrain_only, 1, -1, &hit_geom);
    double ground = 0.0;
    if (dist >= 0 && !IsRobotGeom(hit_geom)) ground = from[2] - dist;
    min_clearance = std::min(min_clearance, p[2] - model_->geom_size[3 * foot_geom_[l]] - ground);
  }
  data_->qpos[2] -= min_clearance - 0.001;
  for (int i = 0; i < 7; ++i) initial_base_pose_[i] = data_->qpos[i];
  mj_forward(model_, data_);
  sensors_.Reset(SensorSample());
}

bool SimWorld::IsRobotGeom(int geom) const {
  if (geom < 0) return false;
  int body = model_->geom_bodyid[geom];
  while (body > 0) {
    if (body == base_body_) return true;
    body = model_->body_parentid[body];
  }
  return false;
}

void SimWorld::ApplyKinematicBase() {
  const auto& k = *options_.kinematic_base;
  const double moving = std::clamp(data_->time - k.start_s, 0.0, k.duration_s);
  const bool active = data_->time >= k.start_s && data_->time < k.start_s + k.duration_s;
  for (int i = 0; i < 7; ++i) data_->qpos[i] = initial_base_pose_[i];
  data_->qpos[0] += k.velocity[0] * moving;
  data_->qpos[1] += k.velocity[1] * moving;
  mju_zero(data_->qvel, 6);
  if (active) {
    data_->qvel[0] = k.velocity[0];
    data_->qvel[1] = k.velocity[1];
  }
}

void SimWorld::ApplyPushes() {
  mjtNum* f = data_->xfrc_applied + 6 * base_body_;
  mju_zero(f, 6);
  for (const auto& push : options_.pushes) {
    if (data_->time >= push.start_s && data_->time < push.start_s + push.duration_s) {
      for (int i = 0; i < 3; ++i) f[i] += push.force[i];
    }
  }
}

StepStatus SimWorld::Step(const hal::JointCommand& incoming, double incoming_received_s) {
  tau_period_mean_.fill(0.0);
  gyro_period_mean_.fill(0.0);
  accel_period_mean_.fill(0.0);
  stepped_ = true;
  // the command in flight that reaches the drives now: the one of `latency` Steps ago,
  // arriving `latency` periods after it was received
  const int latency = options_.perturbations.command_latency_ticks;
  const std::size_t slots = in_flight_.size();
  in_flight_[steps_ % slots] = {incoming, incoming_received_s};
  const hal::JointCommand* command = &incoming;
  double command_received_s = incoming_received_s;
  if (latency > 0) {
    const TimedCommand& late = in_flight_[(steps_ + slots - latency) % slots];
    command = &late.command;
    command_received_s = steps_ >= static_cast<std::uint64_t>(latency)
                             ? late.received_s + latency * options_.control_period_s
                             : data_->time;  // the damping the drives hold at start
  }
  ++steps_;
  for (int s = 0; s < options_.physics_substeps; ++s) {
    const double age = data_->time - command_received_s;
    for (int j = 0; j < hal::kNumJoints; ++j) {
      const DriveOutput out =
          ComputeDriveTorque(options_.drive, *command, j, data_->qpos[qpos_adr_[j]], data_->qvel[dof_adr_[j]], age);
      data_->qfrc_applied[dof_adr_[j]] = out.tau;
      tau_applied_[j] = out.tau;
      drive_status_[j] = out.status;
    }
    ApplyPushes();
    mj_step(model_, data_);
    for (int j = 0; j < hal::kNumJoints; ++j) tau_period_mean_[j] += tau_applied_[j] / options_.physics_substeps;
    for (int i = 0; i < 3; ++i) {
      gyro_period_mean_[i] += data_->sensordata[imu_gyro_adr_ + i] / options_.physics_substeps;
      accel_period_mean_[i] += data_->sensordata[imu_acc_adr_ + i] / options_.physics_substeps;
    }
    if (options_.kinematic_base) ApplyKinematicBase();
    // MuJoCo resets the state (bad qpos/qvel/qacc) or zeroes the controls (bad ctrl) and
    // goes on; either would make the run meaningless, so it ends it
    for (int w :
         {mjWARN_BADQACC, mjWARN_BADQPOS, mjWARN_BADQVEL, mjWARN_CNSTRFULL, mjWARN_CONTACTFULL, mjWARN_BADCTRL}) {
      if (data_->warning[w].number > 0) {
        failure_ = "MuJoCo instability at t = " + std::to_string(data_->time) + " s: warning " + std::to_string(w) +
                   " (index " + std::to_string(data_->warning[w].lastinfo) + ")";
        return StepStatus::kUnstable;
      }
    }
    for (int i = 0; i < model_->nq; ++i) {
      if (!std::isfinite(data_->qpos[i])) {
        failure_ = "non-finite state at t = " + std::to_string(data_->time) + " s";
        return StepStatus::kUnstable;
      }
    }
    if (sensors_.realistic()) sensors_.Record(SensorSample());
  }
  return StepStatus::kOk;
}

sensors::SensorTruth SimWorld::SensorSample() const {
  sensors::SensorTruth t;
  t.stamp_ns = std::llround(data_->time * 1e9);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    t.q[j] = data_->qpos[qpos_adr_[j]];
    t.qd[j] = data_->qvel[dof_adr_[j]];
    t.tau[j] = tau_applied_[j];
  }
  const mjtNum* sd = data_->sensordata;
  for (int i = 0; i < 4; ++i) t.imu.quat_world_imu[i] = sd[imu_quat_adr_ + i];
  for (int i = 0; i < 3; ++i) {
    t.imu.gyro_imu[i] = sd[imu_gyro_adr_ + i];
    t.imu.accel_imu[i] = sd[imu_acc_adr_ + i];
  }
  return t;
}

void SimWorld::FillMeasuredState(hal::RobotState& s) {
  FillState(s);
  sensors_.Apply(s);
}

void SimWorld::FillState(hal::RobotState& s) const {
  s.stamp_ns = std::llround(data_->time * 1e9);
  for (int j = 0; j < hal::kNumJoints; ++j) {
    s.q[j] = data_->qpos[qpos_adr_[j]];
    s.qd[j] = data_->qvel[dof_adr_[j]];
    s.tau[j] = stepped_ ? tau_period_mean_[j] : tau_applied_[j];
    s.drive_status[j] = drive_status_[j];
  }
  const mjtNum* sd = data_->sensordata;
  for (int i = 0; i < 4; ++i) s.imu.quat_world_imu[i] = sd[imu_quat_adr_ + i];
  for (int i = 0; i < 3; ++i) {
    s.imu.gyro_imu[i] = stepped_ ? gyro_period_mean_[i] : sd[imu_gyro_adr_ + i];
    s.imu.accel_imu[i] = stepped_ ? accel_period_mean_[i] : sd[imu_acc_adr_ + i];
  }
  auto& t = s.truth;
  t.valid = 1;
  for (int i = 0; i < 3; ++i) {
    t.p_world_base[i] = data_->qpos[i];
    t.v_world_base[i] = data_->qvel[i];
    t.omega_base[i] = data_->qvel[3 + i];
  }
  for (int i = 0; i < 4; ++i) t.quat_world_base[i] = data_->qpos[3 + i];
  t.foot_contact.fill(0);
  t.foot_normal_force.fill(0.0);
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    for (int l = 0; l < hal::kNumLegs; ++l) {
      if (con.geom1 == foot_geom_[l] || con.geom2 == foot_geom_[l]) {
        mjtNum force[6];
        mj_contactForce(model_, data_, c, force);
        t.foot_contact[l] = 1;
        t.foot_normal_force[l] += force[0];
      }
    }
  }
}

int SimWorld::BodyContact() const {
  for (int c = 0; c < data_->ncon; ++c) {
    const mjContact& con = data_->contact[c];
    const bool r1 = IsRobotGeom(con.geom1), r2 = IsRobotGeom(con.geom2);
    if (r1 == r2) continue;
    const int robot_geom = r1 ? con.geom1 : con.geom2;
    bool foot = false;
    for (int l = 0; l < hal::kNumLegs; ++l) foot |= (robot_geom == foot_geom_[l]);
    if (!foot) return model_->geom_bodyid[robot_geom];
  }
  return 0;
}

int SimWorld::WatchdogJoints() const {
  int n = 0;
  for (auto s : drive_status_) n += (s == hal::DriveStatus::kWatchdogDamping);
  return n;
}

}  // namespace stride::sim
