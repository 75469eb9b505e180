// The 400 Hz side of the locomotion pipeline:
//   operator command (scenario timeline or live, ramped) -> gait::GaitScheduler -> newest motion plan
//   (common::TripleBuffer from the planner, never blocking) -> CoM / base reference, swing
//   trajectories of the swing legs (started at lift-off towards the planned foothold,
//   re-targeted with each new plan; the apex clears the plan's highest terrain along the
//   swing) -> WholeBodyController (friction pyramid of each stance foot about the map
//   normal of its foothold, taken at touch-down; per-foot force caps ramped down before
//   lift-off and up after touch-down) -> joint commands:
//   tau_ff = WBC torques on every joint, plus joint PD towards the swing-foot inverse
//   kinematics on swing legs and low-gain damping on stance legs.
// Every replan_every_n_ticks ticks it publishes a PlannerRequest snapshot. RunPlanner()
// runs one pending planner cycle (lock-step: called between ticks after the command is
// sent, so deterministic); StartPlannerThread() runs them in a thread instead
// (real-time mode).
// The constructor allocates and may throw; Compute() does not allocate, lock or throw.
#pragma once

#include <atomic>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include "app/controller_config.h"
#include "app/locomotion_planner.h"
#include "app/map_service.h"
#include "app/run_log.h"
#include "command/command_timeline.h"
#include "command/command_types.h"
#include "common/triple_buffer.h"
#include "estimation/contact_estimator.h"
#include "estimation/state_estimator.h"
#include "gait/gait_scheduler.h"
#include "swing/swing_trajectory.h"
#include "wbc/whole_body_controller.h"

namespace stride::app {

// The swing's terrain-clearance hook: the planner's highest terrain along the swing
// (swing::SwingClearance; NaN = unknown, ignored). Real-time safe.
class PlannedClearance : public swing::SwingClearance {
 public:
  double max_height_m = std::numeric_limits<double>::quiet_NaN();
  double MaxTerrainHeight(const Eigen::Vector2d&, const Eigen::Vector2d&) const override { return max_height_m; }
};

struct LocomotionStats {
  std::uint64_t wbc_solves = 0, wbc_relaxed = 0, wbc_failed = 0, plans_received = 0;
  std::uint64_t log_records_dropped = 0;  // tick / contact-event logs full
};

class LocomotionController {
 public:
  LocomotionController(const LocomotionSettings& settings, const std::string& root, const model::RobotModel& model,
                       command::CommandTimeline commands);
  ~LocomotionController();

  // A live operator command (command socket), picked up by the tick at time t [s]
  // (may come before Start: it waits). Compute() follows the newest of this and the
  // timeline entries that became due (same tick: the live command). Real-time safe.
  void SetLiveCommand(const command::LiveCommand& command, double t);
  // what the pipeline follows, where it came from, and the ramped velocity command
  const command::OperatorRequest& operator_request() const { return request_; }
  command::CommandSource command_source() const { return request_source_; }
  std::uint64_t live_commands_applied() const { return live_applied_; }
  Eigen::Vector3d commanded_velocity() const { return v_cmd_; }

  // Contact estimate of this tick from the measured torques (estimation::ContactEstimator;
  // SetState done on `data` with the tick's q, qd): the touch-down events of the gait
  // timing, logged with the tick. With a shared estimate (ShareContacts) nothing is
  // computed here: the state estimator's of this tick is read. Real-time safe.
  void EstimateContacts(const model::RobotModel& model, model::RobotData& data, const hal::RobotState& state);
  // Use the contact estimate `estimator` computes in its Update (the EKF's stance flags;
  // estimator->Update runs before EstimateContacts every tick) instead of an own one, so
  // the gait and the EKF see the same contacts and the observer runs once per tick. An
  // estimator without one (ground truth) or null: the own estimate. `estimator` must
  // outlive the controller. Call before the first tick.
  void ShareContacts(const estimation::StateEstimator* estimator);
  const estimation::ContactEstimator& contact_estimator() const {
    return shared_contacts_ ? *shared_contacts_->contact_estimator() : contact_;
  }

  // Takes over from the stand-up behaviour at time t (SetState done on `data`).
  void Start(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base, double t);
  bool started() const { return started_; }
  // One tick (SetState done on `data`). Fills every joint of `command`.
  void Compute(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base,
               const model::Vector12& q, const model::Vector12& qd, double t, double dt, hal::JointCommand& command);

  // The perceived terrain (app/map_service.h): RunPlanner plans on `planner_map`'s newest
  // snapshot (through an app::MapTerrainQuery; blind while there is none or the reader
  // is null); `control_map` is the control thread's reader (touch-down normals). Call
  // before the planner thread starts; the readers must outlive the controller.
  void SetTerrainSource(MapReader* planner_map, MapReader* control_map);
  MapReader* control_map() const { return control_map_; }

  // planner: one pending cycle inline (returns true if it ran), or a thread
  bool RunPlanner();
  void StartPlannerThread();
  void StopPlannerThread();

  const gait::GaitScheduler& scheduler() const { return scheduler_; }
  const LocomotionStats& stats() const { return stats_; }
  const PlannerStats& planner_stats() const { return planner_->stats(); }
  const std::vector<double>& wbc_us() const { return wbc_us_; }
  const BodyReference& reference() const { return ref_; }
  const LocomotionPlanner& planner() const { return *planner_; }
  // run_log.h: per tick and per contact event (read after the run)
  const std::vector<TickRecord>& tick_log() const { return tick_log_; }
  const std::vector<ContactEventRecord>& contact_log() const { return contact_log_; }

 private:
  void LogTick(const model::RobotModel& model, const model::RobotData& data, const model::BaseState& base,
               const std::array<Eigen::Vector3d, 4>& p_foot, double t);
  void PublishRequest(const model::RobotModel& model, model::RobotData& data, const model::BaseState& base, double t,
                      double dt);

  LocomotionSettings settings_;
  std::vector<gait::GaitPattern> gaits_;
  command::CommandTimeline commands_;
  std::vector<int> command_gait_;
  size_t command_index_ = 0;
  command::OperatorRequest request_;  // the newest timeline entry or live command
  double request_t_ = -1e300;         // s, when it became due / was picked up
  command::CommandSource request_source_ = command::CommandSource::kNone;
  std::uint64_t live_applied_ = 0;
  gait::GaitScheduler scheduler_;
  std::unique_ptr<LocomotionPlanner> planner_;
  common::TripleBuffer<PlannerRequest> requests_;
  common::TripleBuffer<PlannerResult> plans_;
  PlannerResult planner_last_;  // planner side: its previous result
  std::uint64_t request_id_ = 0;
  std::uint64_t ticks_ = 0;
  std::thread thread_;
  std::atomic<bool> stop_thread_{false};
  MapReader* planner_map_ = nullptr;  // planner side
  MapReader* control_map_ = nullptr;  // control thread side

  estimation::ContactEstimator contact_;                         // own estimate (not shared)
  const estimation::StateEstimator* shared_contacts_ = nullptr;  // ShareContacts: its estimate
  bool contact_valid_ = false;                                   // the last EstimateContacts gave an estimate
  wbc::WholeBodyController wbc_;
  wbc::WbcInput wbc_in_;
  wbc::WbcOutput wbc_out_;
  std::array<swing::SwingTrajectory, 4> swing_;
  std::array<Eigen::Vector3d, 4> p_stance_{};
  std::array<PlannedClearance, 4> clearance_{};
  std::array<double, 4> touchdown_time_{};  // [s] controller time of the last touch-down
  bool started_ = false;
  double nominal_height_ = 0.5;
  double yaw_unwrapped_ = 0.0;
  Eigen::Vector3d v_cmd_ = Eigen::Vector3d::Zero();  // ramped vx, vy, yaw rate
  BodyReference hold_;                               // before the first plan
  BodyReference ref_;
  LocomotionStats stats_;
  std::vector<double> wbc_us_;
  std::vector<TickRecord> tick_log_;
  std::vector<ContactEventRecord> contact_log_;
};

}  // namespace stride::app
