#include "app/locomotion_planner.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "common/rotations.h"

namespace stride::app {
namespace {

constexpr double kMinPhase = 0.02;  // [s] shorter predicted contact phases are merged
// [m] the swing foot's corridor for the clearance query: foot radius 0.03 plus 0.02
constexpr double kSwingCorridorRadius = 0.05;

Eigen::Vector3d HeadingToWorld(double yaw, const Eigen::Vector2d& v) {
  const Eigen::Vector2d w = Eigen::Rotation2Dd(yaw) * v;
  return {w.x(), w.y(), 0.0};
}

}  // namespace

void EvaluateReference(const motion::MotionPlan& plan, double t, BodyReference* ref) {
  motion::Vector6d pos, vel, acc;
  plan.Evaluate(t, &pos, &vel, &acc);
  ref->p_com = pos.head<3>();
  ref->v_com = vel.head<3>();
  ref->a_com = acc.head<3>();
  ref->quat = common::QuatFromZyx(pos[3], pos[4], pos[5]);
  // small-angle map of the ZYX rates (pitch and roll stay small)
  const double c = std::cos(pos[3]), s = std::sin(pos[3]);
  ref->omega << c * vel[5] - s * vel[4], s * vel[5] + c * vel[4], vel[3];
  ref->domega << c * acc[5] - s * acc[4], s * acc[5] + c * acc[4], acc[3];
}

LocomotionPlanner::LocomotionPlanner(const motion::MotionConfig& motion, const motion::TorsoControlConfig& torso,
                                     const foothold::FootholdConfig& footholds)
    : optimizer_(motion), torso_config_(torso) {
  torso_.Configure(torso_config_);
  footholds_.Configure(footholds);
  placement_.clearance_m = footholds.placement_clearance_m;
  footholds_.Reset();
  stats_.cycle_ms.reserve(1 << 16);
  foothold_log_.reserve(4 * kLogPlannerCycles);
  plan_log_.reserve(kLogPlanSamplesPerCycle * kLogPlannerCycles);
  support_log_.reserve(kLogSupportPhasesPerCycle * kLogPlannerCycles);
}

void LocomotionPlanner::Log(const PlannerRequest& r, const PlannerResult& out) {
  const foothold::FootholdOutput& f = out.footholds;
  for (int leg = 0; leg < 4; ++leg) {
    if (!out.has_touchdown[leg]) continue;
    const foothold::LegFoothold& l = f.legs[leg];
    FootholdRecord rec;
    rec.t = r.t;
    rec.leg = leg;
    const Eigen::Vector3d lip = f.plane.PlanePointToWorld(l.p_plane_desired);
    const Eigen::Vector3d corr = f.plane.PlanePointToWorld(l.p_plane_corrected);
    rec.lip = {lip.x(), lip.y()};
    rec.corrected = {corr.x(), corr.y()};
    rec.qp = {l.p_world_foothold.x(), l.p_world_foothold.y()};
    rec.target = {out.foothold[leg].x(), out.foothold[leg].y(), out.foothold[leg].z()};
    rec.correction = static_cast<int>(l.correction);
    rec.edge = {l.edge.p_world_edge.x(), l.edge.p_world_edge.y()};
    rec.placement = static_cast<int>(out.placement[leg]);
    rec.swing_terrain_max = out.swing_terrain_max_m[leg];
    rec.edge_switch = static_cast<int>(l.edge_switch);
    rec.pair_rise = l.pair_rise_m;
    AppendRecord(foothold_log_, rec, &stats_.log_records_dropped);
  }
  const double duration = out.plan.duration();
  const double dt = duration / (kLogPlanSamplesPerCycle - 1);
  for (std::size_t k = 0; k < kLogPlanSamplesPerCycle && duration > 0.0; ++k) {
    motion::Vector6d pos, vel, acc;
    const double tau = dt * static_cast<double>(k);
    out.plan.Evaluate(tau, &pos, &vel, &acc);
    PlanSampleRecord rec;
    rec.t = out.t_start;
    rec.tau = tau;
    rec.com = {pos[0], pos[1], pos[2]};
    // ZMP on the plane z = z_plane of a point mass (eq 4.19 without L_dot)
    const double g = 9.81, height = pos[2] - out.z_plane, denominator = g + acc[2];
    const double k_zmp = std::abs(denominator) > 1e-6 ? height / denominator : 0.0;
    rec.zmp = {pos[0] - k_zmp * acc[0], pos[1] - k_zmp * acc[1]};
    rec.ypr = {pos[3], pos[4], pos[5]};
    AppendRecord(plan_log_, rec, &stats_.log_records_dropped);
  }
  for (std::size_t q = 0; q < schedule_.phases.size() && q < inputs_.p_plane_foot.size(); ++q) {
    SupportRecord rec;
    rec.t = out.t_start;
    rec.t_start = schedule_.phases[q].t_start;
    rec.duration = schedule_.phases[q].duration;
    for (int leg = 0; leg < 4; ++leg) {
      rec.stance[leg] = schedule_.phases[q].stance[leg];
      const Eigen::Vector3d p = inputs_.p_plane_foot[q][leg] + Eigen::Vector3d(0.0, 0.0, out.z_plane);
      rec.foot[leg] = {p.x(), p.y(), p.z()};
    }
    AppendRecord(support_log_, rec, &stats_.log_records_dropped);
  }
}

double LocomotionPlanner::TerrainHeight(const foothold::TerrainQuery* terrain, const Eigen::Vector3d& p) const {
  if (terrain == nullptr) return p.z();
  const foothold::TerrainSample s = terrain->Sample(p.head<2>());
  return s.known && std::isfinite(s.height_m) ? s.height_m + placement_.foot_radius_m : p.z();
}

void LocomotionPlanner::PredictSchedule(const PlannerRequest& r) {
  gait::GaitScheduler s = r.scheduler;
  const double horizon = s.gait().horizon;
  const int steps = std::max(1, static_cast<int>(std::lround(horizon / r.dt_tick)));
  schedule_.phases.clear();
  schedule_.start_phase = s.phase();
  gait::ContactPhase current;
  current.t_start = 0.0;
  current.stance = s.stance();
  for (int k = 0; k < steps; ++k) {
    s.Advance(r.dt_tick);
    const double t = (k + 1) * r.dt_tick;
    if (s.stance() != current.stance || k + 1 == steps) {
      current.duration = t - current.t_start;
      if (!schedule_.phases.empty() && current.duration < kMinPhase) {
        schedule_.phases.back().duration += current.duration;
      } else {
        schedule_.phases.push_back(current);
      }
      current.t_start = t;
      current.stance = s.stance();
    }
  }
  // a short first phase merges forward instead (it cannot merge backwards)
  if (schedule_.phases.size() > 1 && schedule_.phases[0].duration < kMinPhase) {
    schedule_.phases[1].t_start = 0.0;
    schedule_.phases[1].duration += schedule_.phases[0].duration;
    schedule_.phases.erase(schedule_.phases.begin());
  }
  schedule_.horizon = steps * r.dt_tick;
}

void LocomotionPlanner::Cycle(const PlannerRequest& r, const PlannerResult* previous,
                              const foothold::TerrainQuery* terrain, PlannerResult* out) {
  const auto wall0 = std::chrono::steady_clock::now();
  PredictSchedule(r);
  const size_t np = schedule_.phases.size();
  const Eigen::Vector3d v_des = HeadingToWorld(r.yaw, r.v_heading_des);

  // per leg: first touch-down in the horizon and the stance duration after it
  std::array<double, 4> t_touchdown{}, stance_after{};
  std::array<bool, 4> has_touchdown{};
  for (int leg = 0; leg < 4; ++leg) {
    const auto& g = r.scheduler.gait();
    stance_after[leg] = g.duty_factor[leg] * g.stride_duration;
    for (size_t p = 0; p < np; ++p) {
      const bool was = p == 0 ? r.scheduler.stance(leg) : schedule_.phases[p - 1].stance[leg];
      if (schedule_.phases[p].stance[leg] && !was) {
        has_touchdown[leg] = true;
        t_touchdown[leg] = schedule_.phases[p].t_start;
        double d = 0.0;
        for (size_t q = p; q < np && schedule_.phases[q].stance[leg]; ++q) d += schedule_.phases[q].duration;
        if (d > stance_after[leg] * 0.5) stance_after[leg] = d;
        break;
      }
    }
    if (!has_touchdown[leg] && !r.scheduler.stance(leg)) {
      // in swing and touching down beyond the horizon
      has_touchdown[leg] = true;
      t_touchdown[leg] = r.scheduler.time_to_touchdown(leg);
    }
  }

  // 1 footholds
  foothold::FootholdInput fin;
  for (int leg = 0; leg < 4; ++leg) {
    const bool stance = r.scheduler.stance(leg);
    // the step planned last cycle landed: eq 3.9 must not pull the next one back to it
    if (was_swing_[leg] && stance) {
      footholds_.ResetLeg(leg);
      ++stats_.foothold_resets;
    }
    was_swing_[leg] = !stance;
    fin.p_world_foot_previous[leg] = stance ? r.p_world_foot[leg] : r.p_world_foot_stance[leg];
    fin.p_world_hip[leg] = r.p_world_hip[leg] + v_des * t_touchdown[leg];
    fin.stance_duration_s[leg] = stance_after[leg];
    fin.in_swing[leg] = !stance;
    fin.swing_phase[leg] = stance ? 0.0 : r.scheduler.swing_phase(leg);
  }
  fin.p_world_base = r.p_world_com;
  fin.v_world_base = r.v_world_com;
  fin.v_world_base_desired = v_des;
  fin.omega_world_base_desired = Eigen::Vector3d(0, 0, r.yaw_rate_des);
  foothold::FootholdOutput& fout = out->footholds;
  if (footholds_.Compute(fin, terrain, &fout) != foothold::FootholdStatus::kOk) ++stats_.foothold_fallbacks;
  for (int leg = 0; leg < 4; ++leg) {
    out->foothold[leg] = r.p_world_foot[leg];
    out->foothold_normal[leg] = Eigen::Vector3d::UnitZ();
    out->placement[leg] = foothold::TerrainPlacement::kBlind;
    out->swing_terrain_max_m[leg] = std::numeric_limits<double>::quiet_NaN();
    out->has_touchdown[leg] = has_touchdown[leg];
    if (!has_touchdown[leg]) continue;
    const foothold::LegFoothold& lf = fout.legs[leg];
    ++stats_.foothold_edge_switches[static_cast<int>(lf.edge_switch)];
    if (!lf.p_world_foothold.allFinite()) continue;
    const Eigen::Vector2d disc_centre = fout.plane.PlanePointToWorld(lf.p_plane_hip).head<2>();
    const foothold::PlacedFoothold placed =
        foothold::PlaceOnTerrain(terrain, lf.p_world_foothold, disc_centre, lf.polygon_radius_m, placement_);
    out->foothold[leg] = placed.p_world;
    out->foothold_normal[leg] = placed.normal;
    out->placement[leg] = placed.placement;
    if (placed.placement == foothold::TerrainPlacement::kMovedToSafe) ++stats_.footholds_moved_to_safe;
    if (placed.placement == foothold::TerrainPlacement::kUnsafe) ++stats_.footholds_unsafe;
    if (placed.placement == foothold::TerrainPlacement::kUnknownHeight) ++stats_.footholds_unknown_height;
    if (terrain != nullptr) {
      // the swing goes from its lift-off (a stance leg: from where it stands) to the target
      const Eigen::Vector2d from = fin.p_world_foot_previous[leg].head<2>();
      const foothold::TerrainProfile profile =
          terrain->MaxHeightAlong(from, placed.p_world.head<2>(), kSwingCorridorRadius);
      if (profile.known) out->swing_terrain_max_m[leg] = profile.max_height_m + placement_.foot_radius_m;
    }
  }

  // footholds per contact phase (the motion problem's frame P: z relative to z_plane)
  double z_plane = 0.0;
  for (int leg = 0; leg < 4; ++leg) z_plane += 0.25 * r.p_world_foot_stance[leg].z();
  out->z_plane = z_plane;
  inputs_.schedule = schedule_;
  inputs_.p_plane_foot.assign(np, {});
  for (int leg = 0; leg < 4; ++leg) {
    Eigen::Vector3d p = r.p_world_foot[leg];
    bool first = true;
    double t_first = 0.0;
    for (size_t q = 0; q < np; ++q) {
      const bool was = q == 0 ? r.scheduler.stance(leg) : schedule_.phases[q - 1].stance[leg];
      if (schedule_.phases[q].stance[leg] && !was) {
        if (first) {
          p = out->foothold[leg];
          t_first = schedule_.phases[q].t_start;
          first = false;
        } else {
          p = out->foothold[leg] + v_des * (schedule_.phases[q].t_start - t_first);
          p.z() = TerrainHeight(terrain, p);
        }
      }
      inputs_.p_plane_foot[q][leg] = p - Eigen::Vector3d(0.0, 0.0, z_plane);
    }
  }

  // 2 torso
  motion::TorsoInputs tin;
  tin.p_stance = r.p_world_foot_stance;
  tin.p_target = out->foothold;
  for (int leg = 0; leg < 4; ++leg) tin.swing_phase[leg] = r.scheduler.swing_phase(leg);
  tin.heading = r.yaw;
  if (std::abs(torso_config_.nominal_height - r.nominal_height) > 1e-9) {
    torso_config_.nominal_height = r.nominal_height;
    torso_.Configure(torso_config_);
  }
  if (!torso_initialised_) {
    torso_.Reset(motion::FitPlane(r.p_world_foot_stance));
    torso_initialised_ = true;
    last_t_ = r.t;
  }
  torso_.Update(tin, std::max(0.0, r.t - last_t_));
  last_t_ = r.t;
  torso_.MakePathRegularizer(r.p_world_com.head<2>(), v_des.head<2>(), r.yaw_rate_des, schedule_.horizon,
                             &inputs_.path);
  for (auto& knot : inputs_.path.knots) knot.pose[2] -= z_plane;

  // 3 motion
  inputs_.zeta_init << r.p_world_com - Eigen::Vector3d(0.0, 0.0, z_plane), r.yaw, r.pitch, r.roll;
  const double c = std::cos(r.yaw), s = std::sin(r.yaw);
  const Eigen::Vector3d w = r.omega_world_base;
  inputs_.zeta_dot_init << r.v_world_com, w.z(), -s * w.x() + c * w.y(), c * w.x() + s * w.y();
  inputs_.p_com_hip = r.p_base_com_reach;  // eq 4.22 about the robot's CoM, not its base origin
  inputs_.v_ref = v_des.head<2>();
  inputs_.yaw_rate_ref = r.yaw_rate_des;
  const bool have_previous = previous != nullptr && previous->valid;
  if (have_previous) {
    previous_in_p_ = previous->plan;
    previous_in_p_.states.row(6).array() += previous->z_plane - z_plane;
  }
  inputs_.previous = have_previous ? &previous_in_p_ : nullptr;
  inputs_.previous_time_offset = have_previous ? r.t - previous->t_start : 0.0;
  bool ok = false;
  try {
    const auto status = optimizer_.Plan(inputs_, inputs_.previous, inputs_.previous_time_offset, &out->plan, &result_);
    ok = (status == motion::SolveStatus::kConverged || result_.feasible) && out->plan.states.allFinite();
  } catch (const std::exception&) {
    ok = false;
  }
  // A failed SQP keeps the last solved plan while it still covers the coming
  // kPreviousPlanReserve: it was made for nearly the same footholds and met the ZMP and
  // kinematic constraints, which the bare regularizer (the fallback after that) does not
  // (on stairs its CoM height over the fitted plane stretched the hind legs).
  constexpr double kPreviousPlanReserve = 0.2;  // [s]
  const bool keep_previous = !ok && have_previous && previous->sqp_ok &&
                             r.t - previous->t_start + kPreviousPlanReserve <= previous->plan.duration();
  if (!ok) ++stats_.sqp_failures;
  if (keep_previous) {
    ++stats_.previous_plans_kept;
    out->plan = previous->plan;  // world frame already
  } else if (!ok) {
    const auto& knots = inputs_.path.knots;
    out->plan.junction_times.resize(knots.size());
    out->plan.states.setZero(18, static_cast<Eigen::Index>(knots.size()));
    for (size_t k = 0; k < knots.size(); ++k) {
      out->plan.junction_times[k] = knots[k].t - knots[0].t;
      for (int d = 0; d < 6; ++d) {
        out->plan.states(3 * d, k) = knots[k].pose[d];
        out->plan.states(3 * d + 1, k) = knots[k].velocity[d];
      }
    }
  }
  if (!keep_previous) out->plan.states.row(6).array() += z_plane;  // frame P -> world
  out->sqp_ok = ok || keep_previous;
  out->sqp_iterations = result_.iterations;
  out->request_id = r.id;
  out->t_start = keep_previous ? previous->t_start : r.t;
  out->valid = true;
  out->cycle_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
  ++stats_.cycles;
  Log(r, *out);
  if (stats_.cycle_ms.size() < stats_.cycle_ms.capacity()) stats_.cycle_ms.push_back(out->cycle_ms);
}

}  // namespace stride::app
