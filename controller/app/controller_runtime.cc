#include "app/controller_runtime.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "app/estimator_summary.h"
#include "common/json_file.h"

namespace stride::app {
namespace {

// the controller's own tick-time buffer: 2^20 ticks (43 min at 400 Hz), then no more samples
constexpr std::size_t kTickSamples = std::size_t{1} << 20;
// the loop's timing goes to the command channel every this many ticks (0.1 s at 400 Hz)
constexpr std::uint64_t kTimingPublishTicks = 40;

nlohmann::ordered_json SummaryJson(const common::DurationSummary& s) {
  nlohmann::ordered_json j;
  j["count"] = s.count;
  j["median"] = s.median_us;
  j["p99"] = s.p99_us;
  j["max"] = s.max_us;
  return j;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double Max(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

}  // namespace

const char* ToString(RunEnd end) {
  switch (end) {
    case RunEnd::kRobotShutdown: return "robot_shutdown";
    case RunEnd::kStaleState: return "stale_state";
    case RunEnd::kStopRequested: return "stop_requested";
    case RunEnd::kLinkError: return "link_error";
  }
  return "?";
}

ControllerRuntime::ControllerRuntime(const ControllerConfig& config, const model::RobotModel& model,
                                     const std::string& root, command::CommandTimeline timeline,
                                     command::CommandChannel* channel)
    : config_(config),
      loop_(timeline.empty() && !channel
                ? std::make_unique<ControlLoop>(config, model, root)
                : std::make_unique<ControlLoop>(config, model, root, std::move(timeline), channel)),
      perception_(perception::LoadPerceptionConfigFile(root + "/" + config.perception.config),
                  config.perception.process_every_n_frames, config.perception.map_forward_offset_m, model),
      perception_worker_(perception_, maps_),
      channel_(channel),
      pacer_(std::llround(1e9 / config.control_rate_hz)) {
  report_.tick_us.reserve(kTickSamples);
  maps_.Configure(perception_.processor());
  // blind (perception.use_map false): the map is built and written, nobody plans on it
  if (LocomotionController* locomotion = loop_->locomotion(); locomotion && config.perception.use_map) {
    locomotion->SetTerrainSource(&maps_.planner(), &maps_.control());
  }
}

ControllerRuntime::~ControllerRuntime() { Finish(); }

void ControllerRuntime::Finish() {
  if (planner_thread_started_) loop_->locomotion()->StopPlannerThread();
  planner_thread_started_ = false;
  perception_worker_.Stop();
}

void ControllerRuntime::SendDampingCommand(hal::RobotInterface& robot) {
  robot.WriteCommand(hal::MakeDampingCommand(command_.sequence + 1, state_.sequence, config_.safety.kd_damping));
}

const RunReport& ControllerRuntime::Run(hal::RobotInterface& robot, const volatile std::sig_atomic_t* stop) {
  LocomotionController* locomotion = loop_->locomotion();
  const bool planner_thread = !robot.is_lockstep();
  if (locomotion && planner_thread && !planner_thread_started_) {
    locomotion->StartPlannerThread();
    planner_thread_started_ = true;
  }
  if (!robot.is_lockstep()) perception_worker_.Start();
  // the first state may take as long as the peer takes to come up (stride-sim builds its
  // scene and renders the first depth frame before it; on a loaded machine that outlasts
  // state_timeout_s): it gets connect_timeout_s, every later state state_timeout_s
  const auto timeout_ns = static_cast<std::int64_t>(config_.hal.state_timeout_s * 1e9);
  const auto first_timeout_ns = static_cast<std::int64_t>(config_.hal.connect_timeout_s * 1e9);
  bool got_state = false;
  TickTiming& timing = report_.timing;
  timing.clock_paced = !robot.is_lockstep();
  timing.control_thread = CurrentThreadSchedule();
  pacer_.Stop();
  previous_cycle_ns_ = -1;
  for (std::uint64_t run_tick = 0;; ++run_tick) {
    if (timing.clock_paced && pacer_.started()) timing.pacing_overruns += pacer_.WaitForNextSlot();
    const std::int64_t read_start = hal::MonotonicNowNs();  // clock-paced: the wake-up
    const hal::HalStatus status = robot.ReadState(state_, got_state ? timeout_ns : first_timeout_ns);
    if (stop && *stop != 0) {
      report_.stop_signal = *stop;
      SendDampingCommand(robot);
      report_.end = RunEnd::kStopRequested;
      break;
    }
    if (status == hal::HalStatus::kShutdown) {
      // the peer ended the session; the drives still get the safe command last
      SendDampingCommand(robot);
      report_.end = RunEnd::kRobotShutdown;
      break;
    }
    if (status == hal::HalStatus::kError) {
      loop_->ReportStaleState();
      SendDampingCommand(robot);
      std::fprintf(stderr,
                   "stride-controller: the HAL link failed (%s) after state sequence %llu; "
                   "latched safe damping mode\n",
                   robot.error_number() != 0 ? std::strerror(robot.error_number()) : "no error number",
                   static_cast<unsigned long long>(state_.sequence));
      report_.end = RunEnd::kLinkError;
      break;
    }
    if (status == hal::HalStatus::kTimeout) {
      loop_->ReportStaleState();
      SendDampingCommand(robot);
      std::fprintf(stderr,
                   "stride-controller: no robot state for %.2f s (last state sequence %llu): "
                   "simulator or drives lost; latched safe damping mode\n",
                   got_state ? config_.hal.state_timeout_s : config_.hal.connect_timeout_s,
                   static_cast<unsigned long long>(state_.sequence));
      report_.end = RunEnd::kStaleState;
      break;
    }
    got_state = true;
    const std::int64_t t0 = hal::MonotonicNowNs();
    RecordTiming(read_start, t0, run_tick);
    loop_->Tick(state_, command_);
    robot.WriteCommand(command_);
    const double tick_s = static_cast<double>(hal::MonotonicNowNs() - t0) * 1e-9;
    loop_->ReportTickDuration(tick_s, planner_thread);
    if (report_.tick_us.size() < report_.tick_us.capacity()) report_.tick_us.push_back(tick_s * 1e6);
    // lock-step: the planner cycle that is due runs here, after the command went out
    if (locomotion && !planner_thread) locomotion->RunPlanner();
    Perceive(robot);
    if (channel_ && run_tick % kTimingPublishTicks == 0) PublishTiming();
  }
  if (channel_) PublishTiming();
  return report_;
}

void ControllerRuntime::RecordTiming(std::int64_t read_start_ns, std::int64_t start_ns, std::uint64_t run_tick) {
  TickTiming& timing = report_.timing;
  timing.read_us.Add(static_cast<double>(start_ns - read_start_ns) * 1e-3);
  // clock-paced the cycle begins at the wake-up, else when the state is in hand
  std::int64_t cycle_ns = start_ns;
  if (timing.clock_paced) {
    // the second state sets the phase (see the top of controller_runtime.h); the clock
    // paces from the third on
    if (run_tick == 1) pacer_.Start(start_ns + pacer_.period_ns() / 4);
    if (run_tick < 2) return;
    cycle_ns = read_start_ns;
    timing.latency_us.Add(static_cast<double>(read_start_ns - pacer_.slot_ns()) * 1e-3);
  }
  if (previous_cycle_ns_ >= 0) timing.period_us.Add(static_cast<double>(cycle_ns - previous_cycle_ns_) * 1e-3);
  previous_cycle_ns_ = cycle_ns;
}

void ControllerRuntime::PublishTiming() {
  const TickTiming& timing = report_.timing;
  command::TickTimingStatus& s = channel_->timing.back();
  s.clock_paced = timing.clock_paced;
  s.period = timing.period_us.Summary();
  s.latency = timing.latency_us.Summary();
  s.read = timing.read_us.Summary();
  s.pacing_overruns = timing.pacing_overruns;
  s.policy = PolicyName(timing.control_thread.policy);
  s.priority = timing.control_thread.priority;
  s.cpus = 0;
  for (int cpu = 0; cpu < 64; ++cpu) {
    if (CPU_ISSET(cpu, &timing.control_thread.cpus)) s.cpus |= std::uint64_t{1} << cpu;
  }
  channel_->timing.Publish();
}

// perception after the command went out: lock-step inline (deterministic, off the
// tick), real time handed to the perception thread
void ControllerRuntime::Perceive(hal::RobotInterface& robot) {
  DepthJob& frame = perception_worker_.frame();
  if (!robot.ReadDepthFrame(frame.header, frame.pixels.data())) return;
  // a frame older than two control periods is late (it is still fused: the map takes
  // each frame at its own pose); late frames are counted
  if (state_.stamp_ns - frame.header.stamp_ns > 2 * std::llround(1e9 / config_.control_rate_hz)) {
    ++report_.depth_frames_late;
  }
  // fused at the estimate of its exposure, not the latest one; a frame older than the
  // estimate history (or before the first estimate) has no pose and is dropped
  switch (loop_->estimate_history().At(frame.header.stamp_ns, frame.estimate)) {
    case estimation::HistoryLookup::kInterpolated:
    case estimation::HistoryLookup::kExtrapolated: break;
    case estimation::HistoryLookup::kAfterNewest: ++report_.depth_frames_ahead_of_estimate; break;
    case estimation::HistoryLookup::kTooOld:
    case estimation::HistoryLookup::kEmpty: ++report_.depth_frames_without_estimate; return;
  }
  perception_worker_.Submit();
}

void ControllerRuntime::WritePerceptionOutputs(const std::string& dir) {
  if (dir.empty() || !config_.perception.write_outputs || perception_.stats().frames_fused == 0) return;
  perception_.ProcessNow();
  app::WritePerceptionOutputs(perception_, dir);
}

void ControllerRuntime::WriteLogs(const std::string& dir) const {
  const LocomotionController* l = loop_->locomotion();
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  static const std::vector<double> kNone;
  WriteTimingLog(dir + "/controller_timing.csv", report_.tick_us, l ? l->wbc_us() : kNone,
                 l ? l->planner_stats().cycle_ms : kNone);
  if (l == nullptr || !l->started()) return;
  WriteFootholdLog(dir + "/planner_footholds.csv", l->planner().foothold_log());
  WritePlanLog(dir + "/planner_plan.csv", l->planner().plan_log());
  WriteSupportLog(dir + "/planner_support.csv", l->planner().support_log());
  WriteTickLog(dir + "/controller_ticks.csv", l->tick_log());
  WriteContactEventLog(dir + "/contact_events.csv", l->contact_log());
}

void ControllerRuntime::WriteSummary(const std::string& dir, const hal::RobotInterface& robot,
                                     const command::ServerCounters& commands) const {
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  const ControlLoop& loop = *loop_;
  const auto& c = loop.safety().counters();
  const auto& p = perception_.stats();
  std::string exit_reason = ToString(report_.end);
  if (report_.end == RunEnd::kStopRequested) {
    exit_reason = report_.stop_signal == SIGINT ? "sigint" : report_.stop_signal == SIGTERM ? "sigterm" : "stop";
  }
  nlohmann::ordered_json j;
  j["exit_reason"] = exit_reason;
  j["ticks"] = loop.stats().ticks;
  j["safety_latched"] = loop.safety().latched();
  j["safety_reason"] = ToString(loop.safety().reason());
  j["safety_trips"] = c.trips;
  j["torque_clamps"] = c.torque_clamps;
  j["position_clamps"] = c.position_clamps;
  j["velocity_clamps"] = c.velocity_clamps;
  j["gain_clamps"] = c.gain_clamps;
  j["pd_torque_scalings"] = c.pd_torque_scalings;
  nlohmann::ordered_json by_reason = nlohmann::ordered_json::object();
  for (int r = 1; r < kNumSafetyReasons; ++r) {
    by_reason[ToString(static_cast<SafetyReason>(r))] = c.trips_by_reason[r];
  }
  j["safety_trips_by_reason"] = by_reason;
  j["safety_recoverable"] = loop.safety().latched() && IsRecoverable(loop.safety().reason());
  j["recoveries"] = c.recoveries;
  j["recoveries_refused"] = c.recoveries_refused;
  j["stamp_jumps"] = loop.stats().stamp_jumps;
  j["max_state_gap_s"] = loop.stats().max_state_gap_s;
  j["drive_damped_states"] = loop.stats().drive_damped_states;
  j["drive_damped_states_in_grace"] = loop.stats().drive_damped_states_in_grace;
  j["command_rejected_states"] = loop.stats().command_rejected_states;
  j["torque_limited_states"] = loop.stats().torque_limited_states;
  j["deadline_overruns"] = loop.stats().deadline_overruns;
  j["max_plan_age_s"] = loop.stats().max_plan_age_s;
  // null while the stand-up never finished (nothing judged)
  if (std::isfinite(loop.stats().min_base_height_fraction)) {
    j["min_base_height_fraction"] = loop.stats().min_base_height_fraction;
  } else {
    j["min_base_height_fraction"] = nullptr;
  }
  AddEstimatorSummary(loop, j);
  j["tick_median_us"] = Median(report_.tick_us);
  j["tick_max_us"] = Max(report_.tick_us);
  const TickTiming& timing = report_.timing;
  j["tick_pacing"] = timing.clock_paced ? "clock" : "state";
  j["tick_period_us"] = SummaryJson(timing.period_us.Summary());
  j["tick_latency_us"] = SummaryJson(timing.latency_us.Summary());
  j["tick_read_us"] = SummaryJson(timing.read_us.Summary());
  j["pacing_overruns"] = timing.pacing_overruns;
  nlohmann::ordered_json control_thread;
  control_thread["policy"] = PolicyName(timing.control_thread.policy);
  control_thread["priority"] = timing.control_thread.priority;
  control_thread["cpus"] = nlohmann::ordered_json::array();
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &timing.control_thread.cpus)) control_thread["cpus"].push_back(cpu);
  }
  j["control_thread"] = control_thread;
  j["locked_memory_kib"] = LockedMemoryKib();
  j["hal_link_errors"] = robot.counters().link_errors;
  j["hal_commands_blocked"] = robot.counters().commands_blocked;
  j["depth_frames_fused"] = p.frames_fused;
  j["depth_frames_rejected"] = p.frames_rejected;
  j["depth_frames_dropped"] = robot.depth_frames_dropped();
  j["depth_frames_late"] = report_.depth_frames_late;
  j["depth_frames_dropped_busy"] = perception_worker_.stats().frames_dropped_busy;
  j["depth_frames_without_estimate"] = report_.depth_frames_without_estimate;
  j["depth_frames_ahead_of_estimate"] = report_.depth_frames_ahead_of_estimate;
  j["map_motion_updates"] = p.motion_updates;
  j["map_motion_variance_z_m2"] = p.motion_variance_z_m2;
  const perception::MapDriftCorrector& drift = perception_.drift();
  const perception::MapDriftCounters& dc = drift.counters();
  j["map_drift_correction"] = drift.config().enabled;
  j["map_drift_offset_m"] = drift.offset_m();
  j["map_drift_rate_mps"] = drift.rate_mps();
  j["map_drift_updates"] = dc.updates;
  j["map_drift_corrections"] = dc.corrections;
  j["map_drift_rate_limited"] = dc.rate_limited;
  j["map_drift_feet"] = {{"used", dc.feet[0]},
                         {"swing", dc.feet[1]},
                         {"unknown_cell", dc.feet[2]},
                         {"edge", dc.feet[3]},
                         {"gated", dc.feet[4]}};
  j["map_drift_log_dropped"] = perception_.drift_log_dropped();
  j["map_processings"] = p.frames_processed;
  j["map_observed_cells"] = p.last_observed_cells;
  j["map_safe_cells"] = p.last_safe_cells;
  j["map_snapshots_published"] = perception_worker_.stats().snapshots_published;
  j["map_frame_to_snapshot_median_ms"] = Median(perception_worker_.stats().frame_to_snapshot_ms);
  j["map_frame_to_snapshot_max_ms"] = Max(perception_worker_.stats().frame_to_snapshot_ms);
  if (const auto* l = loop.locomotion()) {
    j["locomotion_started"] = l->started();
    j["gait_mode_at_end"] = gait::ToString(l->scheduler().mode());
    j["wbc_solves"] = l->stats().wbc_solves;
    j["wbc_relaxed"] = l->stats().wbc_relaxed;
    j["wbc_failed"] = l->stats().wbc_failed;
    j["wbc_median_us"] = Median(l->wbc_us());
    j["wbc_max_us"] = Max(l->wbc_us());
    j["plans_received"] = l->stats().plans_received;
    j["planner_cycles"] = l->planner_stats().cycles;
    j["planner_sqp_failures"] = l->planner_stats().sqp_failures;
    j["planner_previous_plans_kept"] = l->planner_stats().previous_plans_kept;
    j["planner_cycle_median_ms"] = Median(l->planner_stats().cycle_ms);
    j["planner_cycle_max_ms"] = Max(l->planner_stats().cycle_ms);
    const PlannerStats& ps = l->planner_stats();
    j["footholds_moved_to_safe"] = ps.footholds_moved_to_safe;
    j["footholds_unsafe"] = ps.footholds_unsafe;
    j["footholds_unknown_height"] = ps.footholds_unknown_height;
    j["foothold_resets"] = ps.foothold_resets;
    for (int k = 1; k < static_cast<int>(ps.foothold_edge_switches.size()); ++k) {
      j[std::string("foothold_edge_switch_") + foothold::ToString(static_cast<foothold::EdgeSwitch>(k))] =
          ps.foothold_edge_switches[k];
    }
    const gait::TouchdownCounters& td = l->scheduler().touchdown_counters();
    j["touchdowns_early"] = td.early_touchdowns;
    j["touchdowns_late"] = td.late_touchdowns;
    j["touchdowns_missed"] = td.missed_touchdowns;
    j["gait_clock_held_s"] = td.clock_held_s;
    j["log_records_dropped"] = ps.log_records_dropped + l->stats().log_records_dropped;
    j["live_commands_applied"] = l->live_commands_applied();
    j["socket_commands_accepted"] = commands.accepted;
    j["socket_commands_rejected"] = commands.rejected;
    j["socket_replies_dropped"] = commands.replies_dropped;
    j["socket_clients_throttled"] = commands.clients_throttled;
    j["socket_clients_evicted"] = commands.clients_evicted;
    j["socket_clients_timed_out"] = commands.clients_timed_out;
  }
  common::WriteFileAtomically(dir + "/controller_summary.json", common::DumpJson(j));
}

void CheckControllerConfiguration(const ControllerConfig& config, const model::RobotModel& model,
                                  const std::string& root, const command::CommandTimeline& timeline) {
  const ControlLoop loop(config, model, root, timeline, nullptr);
  perception::LoadPerceptionConfigFile(root + "/" + config.perception.config);
}

}  // namespace stride::app
