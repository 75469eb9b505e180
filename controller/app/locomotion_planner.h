// The locomotion planner: footholds -> torso orientation -> CoM motion plan (SQP), one
// cycle per PlannerRequest (a fixed-size snapshot the 400 Hz loop takes every
// replan_every_n_ticks ticks). The contact schedule over the horizon is predicted by
// advancing a copy of the loop's gait::GaitScheduler, so it is what the loop will execute.
//   1 footholds: foothold::FootholdGenerator (LIP feed-forward + feedback, terrain
//     correction eq 3.4-3.6 through the TerrainQuery, QP) for each leg's next touch-down,
//     then foothold::PlaceOnTerrain: the height from the elevation map, a foothold on an
//     unsafe cell moved to the nearest safe one in reach (or counted as unsafe); later
//     stance periods in the horizon repeat it shifted by the commanded velocity, each
//     with the map height there. The generator's eq 3.9 memory of a leg is reset when
//     the step it planned for has landed (swing -> stance between two cycles);
//   2 torso: motion::TorsoController (plane through the stance feet, blended to the
//     terrain-height targets with the swing phase, low-pass, lambda) -> path regularizer;
//   3 motion: motion::MotionOptimizer (config/motion backend, the SQP) warm-started and
//     regularised with the previous plan; if it fails the regularizer itself is the plan;
//   4 swing clearance: per leg the highest map point along lift-off -> target
//     (TerrainQuery::MaxHeightAlong) for the swing trajectory's apex.
// Without a terrain query (blind) every height is the virtual plane's and 4 is NaN.
// Frames: world; the motion problem is posed in a horizontal frame P whose origin is at
// the mean height of the latest stance feet (the ZMP plane; plans are returned in world).
// Not real-time safe (allocates): run in the planner thread, or in lock-step between ticks.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

#include "app/run_log.h"
#include "foothold/foothold_generator.h"
#include "foothold/terrain_placement.h"
#include "gait/gait_scheduler.h"
#include "model/robot_model.h"
#include "motion/motion_optimizer.h"
#include "motion/torso_control.h"

namespace stride::app {

struct PlannerRequest {
  std::uint64_t id = 0;           // 0: none yet
  double t = 0.0;                 // controller time of the snapshot [s]
  double dt_tick = 0.0025;        // control period, step of the schedule prediction [s]
  gait::GaitScheduler scheduler;  // copy at the snapshot (request included)
  Eigen::Vector3d p_world_com = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_world_com = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_world_base = Eigen::Vector3d::Zero();
  double yaw = 0.0, pitch = 0.0, roll = 0.0;                // measured, yaw unwrapped [rad]
  std::array<Eigen::Vector3d, 4> p_world_foot{};            // measured foot centres
  std::array<Eigen::Vector3d, 4> p_world_foot_stance{};     // latest stance / lift-off position
  std::array<Eigen::Vector3d, 4> p_world_hip{};             // HFE joint centres
  std::array<Eigen::Vector3d, 4> p_base_com_reach{};        // CoM -> reach centre (model::ReachCentre), base frame [m]
  Eigen::Vector2d v_heading_des = Eigen::Vector2d::Zero();  // [m/s] heading frame (ramped)
  double yaw_rate_des = 0.0;                                // [rad/s]
  double nominal_height = 0.5;                              // CoM height above the stance-feet plane [m]
};

struct PlannerResult {
  std::uint64_t request_id = 0;
  bool valid = false;
  double t_start = 0.0;                       // controller time of plan time 0 [s]
  motion::MotionPlan plan;                    // CoM (x y z) and base (yaw pitch roll), world frame
  std::array<Eigen::Vector3d, 4> foothold{};  // next touch-down target of each leg
  std::array<bool, 4> has_touchdown{};        // false: no touch-down coming (foothold = the foot)
  // per leg: map normal at the foothold (UnitZ blind / unknown), how the foothold met the
  // terrain, and the foot-centre height over the highest terrain along lift-off -> target
  // (map height + foot radius; NaN: blind / unknown) [m]. Footholds are foot centres too.
  std::array<Eigen::Vector3d, 4> foothold_normal{};
  std::array<foothold::TerrainPlacement, 4> placement{};
  std::array<double, 4> swing_terrain_max_m{};
  foothold::FootholdOutput footholds;  // the generator's account (LIP, corrected, QP)
  double z_plane = 0.0;                // height of the motion problem's frame P [m]
  bool sqp_ok = false;                 // false: the regularizer was used (true also when a failed
                                       // SQP kept the previous solved plan, t_start its own)
  int sqp_iterations = 0;
  double cycle_ms = 0.0;  // wall time of the cycle
};

struct PlannerStats {
  std::uint64_t cycles = 0, sqp_failures = 0, foothold_fallbacks = 0;
  std::uint64_t previous_plans_kept = 0;  // SQP failures answered with the last solved plan
  // footholds of legs with a coming touch-down, per cycle and leg, by placement
  std::uint64_t footholds_moved_to_safe = 0, footholds_unsafe = 0, footholds_unknown_height = 0;
  std::uint64_t foothold_resets = 0;  // ResetLeg calls (a planned step landed)
  // planner cycles per leg with a touch-down whose edge correction a rule changed, by
  // foothold::EdgeSwitch (index 0: unchanged or no edge)
  std::array<std::uint64_t, foothold::kNumEdgeSwitches> foothold_edge_switches{};
  std::uint64_t log_records_dropped = 0;  // the planner logs were full
  std::vector<double> cycle_ms;           // per cycle (reserved; the planner thread appends)
};

class LocomotionPlanner {
 public:
  LocomotionPlanner(const motion::MotionConfig& motion, const motion::TorsoControlConfig& torso,
                    const foothold::FootholdConfig& footholds);
  // Computes `out` for `request`. `previous` (may be null) is the last plan; `terrain`
  // (may be null: blind, flat-ground planning) is the newest perceived terrain.
  void Cycle(const PlannerRequest& request, const PlannerResult* previous, const foothold::TerrainQuery* terrain,
             PlannerResult* out);
  const PlannerStats& stats() const { return stats_; }
  // foot centres stand this far above the map surface (model::FootRadius) [m]
  void SetFootRadius(double radius_m) { placement_.foot_radius_m = radius_m; }
  // the logs of run_log.h (read after the planner thread stopped)
  const std::vector<FootholdRecord>& foothold_log() const { return foothold_log_; }
  const std::vector<PlanSampleRecord>& plan_log() const { return plan_log_; }
  const std::vector<SupportRecord>& support_log() const { return support_log_; }

 private:
  void PredictSchedule(const PlannerRequest& r);
  void Log(const PlannerRequest& r, const PlannerResult& out);
  // terrain height at a horizon foothold (the plane's z when blind / unknown)
  double TerrainHeight(const foothold::TerrainQuery* terrain, const Eigen::Vector3d& p) const;

  motion::MotionOptimizer optimizer_;
  motion::TorsoController torso_;
  motion::TorsoControlConfig torso_config_;
  foothold::FootholdGenerator footholds_;
  foothold::PlacementParams placement_;
  std::array<bool, 4> was_swing_{};   // leg state at the previous cycle (eq 3.9 resets)
  motion::MotionPlan previous_in_p_;  // previous plan shifted into this cycle's frame P
  bool torso_initialised_ = false;
  double last_t_ = 0.0;
  gait::ContactSchedule schedule_;
  motion::MotionInputs inputs_;
  motion::SolveResult result_;
  PlannerStats stats_;
  std::vector<FootholdRecord> foothold_log_;
  std::vector<PlanSampleRecord> plan_log_;
  std::vector<SupportRecord> support_log_;
};

// zeta (x y z yaw pitch roll) of the plan at time t -> WBC references (world frame).
struct BodyReference {
  Eigen::Vector3d p_com = Eigen::Vector3d::Zero(), v_com = Eigen::Vector3d::Zero(), a_com = Eigen::Vector3d::Zero();
  Eigen::Vector4d quat{1, 0, 0, 0};
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), domega = Eigen::Vector3d::Zero();
};
void EvaluateReference(const motion::MotionPlan& plan, double t, BodyReference* ref);

}  // namespace stride::app
