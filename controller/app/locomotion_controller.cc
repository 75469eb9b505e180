#include "app/locomotion_controller.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "app/map_terrain_query.h"
#include "common/rotations.h"
#include "estimation/contact_config.h"
#include "foothold/foothold_config.h"
#include "hal/robot_interface.h"
#include "motion/motion_config.h"
#include "wbc/wbc_config.h"

namespace stride::app {
namespace {

double Approach(double value, double target, double step) { return value + std::clamp(target - value, -step, step); }

// time until a stance leg lifts off by its pattern (infinite when no lift-off is coming:
// standing, stopping, or a leg held in stance at the start of a gait) [s]
double TimeToLiftoff(const gait::GaitScheduler& s, int leg) {
  const auto& g = s.gait();
  const double d = g.duty_factor[leg];
  if (s.mode() != gait::GaitMode::kWalk || d >= 1.0) return std::numeric_limits<double>::infinity();
  double u = s.phase() - g.phase_offset[leg];
  u -= std::floor(u);
  return u < d ? (d - u) * g.stride_duration : std::numeric_limits<double>::infinity();
}

// the force cap of a ramp: min_force at 0, weight at 1
double RampCap(double fraction, double min_force, double weight) {
  return min_force + (weight - min_force) * std::clamp(fraction, 0.0, 1.0);
}

}  // namespace

LocomotionController::LocomotionController(const LocomotionSettings& s, const std::string& root,
                                           const model::RobotModel& model, command::CommandTimeline commands)
    : settings_(s), commands_(std::move(commands)), wbc_(model, wbc::LoadWbcConfig(root + "/" + s.wbc_config)) {
  for (const auto& name : s.gaits) {
    gaits_.push_back(gait::LoadGaitPattern(root + "/" + s.gait_dir + "/" + name + ".yaml"));
  }
  const estimation::ContactConfig contact_config = estimation::LoadContactConfigFile(root + "/" + s.contact_config);
  scheduler_.Configure(&gaits_, contact_config.touchdown);
  for (const auto& c : commands_) {
    const int g = scheduler_.FindGait(c.gait);
    if ((c.behavior == command::Behavior::kWalk) && g < 0) {
      throw std::invalid_argument("command at t = " + std::to_string(c.t) + " s: gait '" + c.gait +
                                  "' is not in locomotion.gaits");
    }
    for (int i = 0; i < 3; ++i) {
      if ((c.behavior == command::Behavior::kWalk) && !(std::abs(c.velocity[i]) <= s.command_velocity_limits[i])) {
        throw std::invalid_argument("command at t = " + std::to_string(c.t) + " s: velocity[" + std::to_string(i) +
                                    "] = " + std::to_string(c.velocity[i]) +
                                    " is beyond locomotion.command_velocity_limits (+-" +
                                    std::to_string(s.command_velocity_limits[i]) + ")");
      }
    }
    command_gait_.push_back(g);
  }
  planner_ = std::make_unique<LocomotionPlanner>(motion::LoadMotionConfig(root + "/" + s.motion_config),
                                                 motion::LoadTorsoControlConfig(root + "/" + s.torso_config),
                                                 foothold::LoadFootholdConfigFile(root + "/" + s.foothold_config));
  planner_->SetFootRadius(model::FootRadius(model));
  contact_.Configure(model, contact_config.estimator);
  const auto swing_config = swing::LoadSwingConfigFile(root + "/" + s.swing_config);
  for (auto& sw : swing_) sw.Configure(swing_config);
  // reserve every buffer the tick or the planner handover touches
  for (int i = 0; i < 3; ++i) {
    requests_.back() = PlannerRequest{};
    requests_.Publish();
  }
  wbc_us_.reserve(1 << 20);
  tick_log_.reserve(kLogTicks);
  contact_log_.reserve(kLogContactEvents);
}

void LocomotionController::ShareContacts(const estimation::StateEstimator* estimator) {
  shared_contacts_ = estimator && estimator->contact_estimator() ? estimator : nullptr;
}

void LocomotionController::EstimateContacts(const model::RobotModel& model, model::RobotData& data,
                                            const hal::RobotState& state) {
  if (shared_contacts_) {
    contact_valid_ = shared_contacts_->contact_valid();
    return;
  }
  const estimation::ContactEstimateStatus status = contact_.Update(model, data, state);
  contact_valid_ =
      status == estimation::ContactEstimateStatus::kOk || status == estimation::ContactEstimateStatus::kInitialized;
}

void LocomotionController::LogTick(const model::RobotModel& model, const model::RobotData& data,
                                   const model::BaseState& base, const std::array<Eigen::Vector3d, 4>& p_foot,
                                   double t) {
  TickRecord rec;
  rec.t = t;
  const common::ZyxAngles ref = common::ZyxFromQuat(ref_.quat);
  const common::ZyxAngles now = common::ZyxFromQuat(base.quat_world_base);
  const Eigen::Vector3d& com = wbc_.dynamics().p_world_com;
  for (int k = 0; k < 3; ++k) {
    rec.com_ref[k] = static_cast<float>(ref_.p_com[k]);
    rec.com[k] = static_cast<float>(com[k]);
    rec.p_base[k] = static_cast<float>(base.p_world_base[k]);
    rec.v_base[k] = static_cast<float>(base.v_world_base[k]);
  }
  rec.ypr_ref = {static_cast<float>(ref.yaw), static_cast<float>(ref.pitch), static_cast<float>(ref.roll)};
  rec.ypr = {static_cast<float>(now.yaw), static_cast<float>(now.pitch), static_cast<float>(now.roll)};
  for (int leg = 0; leg < 4; ++leg) {
    rec.reach_foot[leg] = static_cast<float>((model::ReachCentre(model, data, leg) - p_foot[leg]).norm());
    rec.stance[leg] = scheduler_.stance(leg) ? 1 : 0;
    rec.contact[leg] = contact_valid_ ? (contact_estimator().contact(leg) ? 1 : 0) : 255;
    rec.foot_force[leg] = contact_valid_ ? static_cast<float>(contact_estimator().estimate().normal_force[leg])
                                         : std::numeric_limits<float>::quiet_NaN();
  }
  AppendRecord(tick_log_, rec, &stats_.log_records_dropped);
  for (int leg = 0; leg < 4; ++leg) {
    if (!scheduler_.lifted_off(leg) && !scheduler_.touched_down(leg)) continue;
    ContactEventRecord ev;
    ev.t = t;
    ev.leg = leg;
    ev.kind = scheduler_.lifted_off(leg) ? ContactEventKind::kLiftoff : ContactEventKind::kTouchdown;
    ev.foot = {p_foot[leg].x(), p_foot[leg].y(), p_foot[leg].z()};
    AppendRecord(contact_log_, ev, &stats_.log_records_dropped);
  }
}

LocomotionController::~LocomotionController() { StopPlannerThread(); }

void LocomotionController::Start(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base,
                                 double t) {
  const Eigen::Vector3d com = model::CenterOfMass(model, data);
  double mean_foot_z = 0.0;
  for (int leg = 0; leg < 4; ++leg) {
    p_stance_[leg] = model::FootPosition(model, data, leg);
    mean_foot_z += 0.25 * p_stance_[leg].z();
  }
  nominal_height_ = com.z() - mean_foot_z + settings_.height_offset_m;
  const double yaw = common::ZyxFromQuat(base.quat_world_base).yaw;
  yaw_unwrapped_ = yaw;
  hold_ = BodyReference{};
  hold_.p_com = com;
  hold_.quat = common::QuatFromZyx(yaw, 0.0, 0.0);
  ref_ = hold_;
  touchdown_time_.fill(-1e9);  // every foot fully loaded
  started_ = true;
  ticks_ = 0;
  (void)t;
}

void LocomotionController::PublishRequest(const model::RobotModel& model, model::RobotData& data,
                                          const model::BaseState& base, double t, double dt) {
  PlannerRequest& r = requests_.back();
  r.id = ++request_id_;
  r.t = t;
  r.dt_tick = dt;
  r.scheduler = scheduler_;
  const auto& dyn = wbc_.dynamics();
  r.p_world_com = dyn.p_world_com;
  r.v_world_com = dyn.v_world_com;
  r.omega_world_base = dyn.R_world_base * base.omega_base;
  const common::ZyxAngles angles = common::ZyxFromQuat(base.quat_world_base);
  r.pitch = angles.pitch;
  r.roll = angles.roll;
  r.yaw = yaw_unwrapped_;
  for (int leg = 0; leg < 4; ++leg) {
    r.p_world_foot[leg] = dyn.p_world_foot[leg];
    r.p_world_foot_stance[leg] = p_stance_[leg];
    r.p_world_hip[leg] = model::HipPosition(model, data, leg);
    r.p_base_com_reach[leg] = dyn.R_world_base.transpose() * (model::ReachCentre(model, data, leg) - dyn.p_world_com);
  }
  r.v_heading_des = v_cmd_.head<2>();
  r.yaw_rate_des = v_cmd_.z();
  r.nominal_height = nominal_height_;
  requests_.Publish();
}

void LocomotionController::SetLiveCommand(const command::LiveCommand& command, double t) {
  request_ = command.request;
  request_t_ = t;
  request_source_ = command::CommandSource::kLive;
  ++live_applied_;
}

void LocomotionController::Compute(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base,
                                   const model::Vector12& q, const model::Vector12& qd, double t, double dt,
                                   hal::JointCommand& command) {
  // operator command: the newest of the timeline entries that became due and the live
  // command (SetLiveCommand); an entry older than the live command is skipped
  for (; command_index_ < commands_.size() && commands_[command_index_].t <= t; ++command_index_) {
    const auto& c = commands_[command_index_];
    if (c.t <= request_t_) continue;
    request_ =
        command::OperatorRequest{(c.behavior == command::Behavior::kWalk), command_gait_[command_index_], c.velocity};
    request_t_ = c.t;
    request_source_ = command::CommandSource::kTimeline;
  }
  const bool walk = request_.walk;
  const int gait = walk ? request_.gait : scheduler_.gait_index();
  Eigen::Vector3d v_target = Eigen::Vector3d::Zero();
  if (walk) v_target << request_.velocity[0], request_.velocity[1], request_.velocity[2];
  // velocity ramps to zero before a stop, the stop happens when it got there
  const bool moving = v_cmd_.head<2>().norm() > 0.02 || std::abs(v_cmd_.z()) > 0.05;
  scheduler_.SetRequest(walk || moving, gait);
  if (scheduler_.mode() == gait::GaitMode::kStand) v_target.setZero();
  v_cmd_.x() = Approach(v_cmd_.x(), v_target.x(), settings_.max_acceleration * dt);
  v_cmd_.y() = Approach(v_cmd_.y(), v_target.y(), settings_.max_acceleration * dt);
  v_cmd_.z() = Approach(v_cmd_.z(), v_target.z(), settings_.max_yaw_acceleration * dt);
  // touch-down events from the contact estimate (early / late / missed, gait_scheduler.h);
  // without a valid estimate this tick, the blind schedule
  if (scheduler_.touchdown_config().use_contact && contact_valid_) {
    scheduler_.Advance(dt, contact_estimator().contact());
  } else {
    scheduler_.Advance(dt);
  }

  const double yaw = common::ZyxFromQuat(base.quat_world_base).yaw;
  yaw_unwrapped_ += std::remainder(yaw - yaw_unwrapped_, 2.0 * M_PI);

  // newest plan
  const bool new_plan = plans_.Acquire();
  const PlannerResult& plan = plans_.front();
  if (new_plan) ++stats_.plans_received;

  std::array<Eigen::Vector3d, 4> p_foot;
  for (int leg = 0; leg < 4; ++leg) {
    p_foot[leg] = model::FootPosition(model, data, leg);
    if (scheduler_.stance(leg) && !scheduler_.touched_down(leg)) p_stance_[leg] = p_foot[leg];
    if (scheduler_.touched_down(leg)) {
      p_stance_[leg] = p_foot[leg];
      touchdown_time_[leg] = t;
      // eq 5.3 about the map normal of the foothold the leg was sent to
      const Eigen::Vector3d n = plan.valid ? plan.foothold_normal[leg] : Eigen::Vector3d::UnitZ();
      wbc_in_.n_world_terrain[leg] = n.allFinite() && n.z() > 0.1 ? n.normalized() : Eigen::Vector3d::UnitZ();
    }
  }
  if (plan.valid) {
    EvaluateReference(plan.plan, t - plan.t_start, &ref_);
  } else {
    ref_ = hold_;
  }

  wbc_in_.base = base;
  wbc_in_.q = q;
  wbc_in_.qd = qd;
  wbc_in_.p_world_com_ref = ref_.p_com;
  wbc_in_.v_world_com_ref = ref_.v_com;
  wbc_in_.a_world_com_ref = ref_.a_com;
  wbc_in_.quat_world_base_ref = ref_.quat;
  wbc_in_.omega_world_base_ref = ref_.omega;
  wbc_in_.domega_world_base_ref = ref_.domega;
  const double weight = model.total_mass() * 9.81;
  const double min_force = wbc_.config().min_normal_force;
  int num_stance = 0;
  for (int leg = 0; leg < 4; ++leg) num_stance += scheduler_.stance(leg) ? 1 : 0;
  for (int leg = 0; leg < 4; ++leg) {
    const bool stance = scheduler_.stance(leg);
    wbc_in_.stance[leg] = stance;
    // force ramps while at least three feet stand (with two, no one takes over the load):
    // unload before lift-off, load after touch-down; swing feet carry no force anyway
    wbc_in_.max_normal_force[leg] = std::numeric_limits<double>::infinity();
    if (stance && num_stance > 2) {
      const double up = settings_.load_time_s > 0 ? (t - touchdown_time_[leg]) / settings_.load_time_s : 1.0;
      const double down = settings_.unload_time_s > 0 ? TimeToLiftoff(scheduler_, leg) / settings_.unload_time_s : 1.0;
      wbc_in_.max_normal_force[leg] = RampCap(std::min(up, down), min_force, weight);
    }
    if (stance) continue;
    const Eigen::Vector3d target = plan.valid ? plan.foothold[leg] : p_stance_[leg];
    clearance_[leg].max_height_m =
        plan.valid ? plan.swing_terrain_max_m[leg] : std::numeric_limits<double>::quiet_NaN();
    const double ts = scheduler_.swing_time(leg);
    if (scheduler_.lifted_off(leg) || !swing_[leg].started()) {
      swing_[leg].Start(p_stance_[leg], target, scheduler_.swing_duration(leg), &clearance_[leg]);
    } else if (new_plan) {
      swing_[leg].Retarget(ts, target, &clearance_[leg]);
    }
    // a late touch-down: past the planned touch-down without contact, the foot goes on down
    const swing::SwingState s = scheduler_.in_extension(leg)
                                    ? swing_[leg].EvaluateExtension(scheduler_.time_in_extension(leg))
                                    : swing_[leg].Evaluate(ts);
    // keep the reference inside the leg's reach (a stretched knee is singular)
    const Eigen::Vector3d p_hip = model::HipPosition(model, data, leg);
    const Eigen::Vector3d reach = s.p_world_foot - p_hip;
    const double reach_norm = reach.norm();
    wbc_in_.p_world_foot_ref[leg] = reach_norm > settings_.max_swing_reach_m
                                        ? Eigen::Vector3d(p_hip + reach * (settings_.max_swing_reach_m / reach_norm))
                                        : s.p_world_foot;
    wbc_in_.v_world_foot_ref[leg] = s.v_world_foot;
    wbc_in_.a_world_foot_ref[leg] = s.a_world_foot;
  }
  const std::int64_t t0 = hal::MonotonicNowNs();
  const wbc::WbcStatus status = wbc_.Solve(wbc_in_, wbc_out_);
  if (wbc_us_.size() < wbc_us_.capacity()) wbc_us_.push_back((hal::MonotonicNowNs() - t0) * 1e-3);
  ++stats_.wbc_solves;
  if (status == wbc::WbcStatus::kRelaxed) ++stats_.wbc_relaxed;
  if (status == wbc::WbcStatus::kLevelFailed || status == wbc::WbcStatus::kInvalidInput) ++stats_.wbc_failed;

  const auto& dyn = wbc_.dynamics();
  for (int leg = 0; leg < 4; ++leg) {
    const int j0 = 3 * leg;
    Eigen::Vector3d q_des = q.segment<3>(j0), qd_des = qd.segment<3>(j0);
    std::array<double, 3> kp = settings_.stance_kp, kd = settings_.stance_kd;
    if (status != wbc::WbcStatus::kInvalidInput) {
      qd_des += wbc_out_.u_dot.segment<3>(6 + j0) * dt;
    }
    if (!scheduler_.stance(leg)) {
      // joint-space tracking of the swing foot: one damped Newton step of the leg IK
      const Eigen::Matrix3d J = dyn.J_world_foot[leg].block<3, 3>(0, 6 + j0);
      const Eigen::Vector3d v_legs = J * qd.segment<3>(j0);
      const Eigen::Vector3d v_rest = dyn.v_world_foot[leg] - v_legs;
      const Eigen::Matrix3d A = J.transpose() * J + 1e-4 * Eigen::Matrix3d::Identity();
      const Eigen::Matrix3d Jinv = A.inverse() * J.transpose();
      Eigen::Vector3d dq = Jinv * (wbc_in_.p_world_foot_ref[leg] - dyn.p_world_foot[leg]);
      dq = dq.cwiseMax(-0.3).cwiseMin(0.3);
      q_des += dq;
      qd_des = Jinv * (wbc_in_.v_world_foot_ref[leg] - v_rest);
      kp = settings_.swing_kp;
      kd = settings_.swing_kd;
    }
    for (int k = 0; k < 3; ++k) {
      const int j = j0 + k;
      command.mode[j] = hal::DriveMode::kPdTorque;
      command.q_des[j] = q_des[k];
      command.qd_des[j] = qd_des[k];
      command.tau_ff[j] = status == wbc::WbcStatus::kInvalidInput ? 0.0 : wbc_out_.tau[j];
      command.kp[j] = kp[k];
      command.kd[j] = kd[k];
    }
  }
  LogTick(model, data, base, p_foot, t);
  if (ticks_ % static_cast<std::uint64_t>(settings_.replan_every_n_ticks) == 0) {
    PublishRequest(model, data, base, t, dt);
  }
  ++ticks_;
}

bool LocomotionController::RunPlanner() {
  if (!requests_.Acquire()) return false;
  const PlannerRequest& r = requests_.front();
  if (r.id == 0) return false;
  const MapSnapshot* map = planner_map_ ? planner_map_->Acquire() : nullptr;
  if (map) {
    const MapTerrainQuery terrain(*map);
    planner_->Cycle(r, &planner_last_, &terrain, &plans_.back());
  } else {
    planner_->Cycle(r, &planner_last_, nullptr, &plans_.back());
  }
  planner_last_ = plans_.back();
  plans_.Publish();
  return true;
}

void LocomotionController::SetTerrainSource(MapReader* planner_map, MapReader* control_map) {
  planner_map_ = planner_map;
  control_map_ = control_map;
}

void LocomotionController::StartPlannerThread() {
  if (thread_.joinable()) return;
  stop_thread_ = false;
  thread_ = std::thread([this] {
    while (!stop_thread_.load(std::memory_order_relaxed)) {
      if (!RunPlanner()) std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
}

void LocomotionController::StopPlannerThread() {
  stop_thread_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace stride::app
