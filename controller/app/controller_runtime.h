// The running controller: the read -> estimate -> tick -> write -> plan -> perceive loop
// over one HAL backend, and the summary it leaves (controller_summary.json).
//
// One Run() call drives the robot until the backend shuts down, the state goes stale
// or the link fails (no state within hal.state_timeout_s, or a HAL error: the safe
// damping command goes out and the safety layer latches), or a stop is requested.
// Whatever ends the run, the last command written is the safe damping command.
// Lock-step backends (hal::RobotInterface::is_lockstep) get the deterministic schedule:
// the due planner cycle and the depth frame (fusion, processing, map snapshot) are
// handled in this thread after the command went out (the planner allocates there).
// Real-time backends get the planner and perception in their own threads, started by
// the first Run() and stopped by Finish(): the control thread only reads the depth frame
// into a preallocated slot and hands it over (app/perception_worker.h); frames the busy
// perception thread could not take are counted (depth_frames_dropped_busy).
// Each depth frame goes with the estimate of its exposure stamp from the control loop's
// estimate history (a frame older than the history is dropped and counted).
// Processed maps are published as snapshots (app/map_service.h); with
// perception.use_map the locomotion controller plans on them.
//
// Pacing and timing (RunReport::timing; controller_summary.json; `status`, ten times a
// second through CommandChannel::timing). Lock-step: the robot's states pace the loop
// (the simulator advances when the command is written). Real time: the loop's own
// absolute clock (app/tick_pacer.h: clock_nanosleep TIMER_ABSTIME on CLOCK_MONOTONIC,
// slots one control period apart, a slot already past is skipped and counted as a
// pacing overrun); after each wake-up the backend's ReadState returns the state of the
// period (the simulator's newest, waited for when it is late; or one EtherCAT exchange).
// The first state of a Run may have waited in the link; the second is waited for, so
// its arrival is the robot's phase: the slots lie a quarter period after it (the
// simulator's state of the period is there, and the command reaches it before its next
// period starts). Per tick, into fixed histograms (common/duration_histogram.h; nothing
// allocated), in us: the period (between consecutive wake-ups; lock-step: between the
// arrivals of consecutive states), the latency (clock-paced: from the slot to the
// wake-up, the scheduler's wake-up latency) and the read (ReadState: the wait for the
// state, or the bus round trip). The control thread's scheduling (app/realtime.h) is read
// at the start of each Run.
//
// Configure (constructor) allocates and may throw. With a real-time backend the loop
// does not allocate in the control thread (tick times go into a buffer reserved up
// front; tests/app/controller_runtime_test.cc proves it).
#pragma once

#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "app/control_loop.h"
#include "app/controller_config.h"
#include "app/map_service.h"
#include "app/perception_pipeline.h"
#include "app/perception_worker.h"
#include "app/realtime.h"
#include "app/tick_pacer.h"
#include "command/command_timeline.h"
#include "command/command_types.h"
#include "common/duration_histogram.h"
#include "hal/robot_interface.h"
#include "model/robot_model.h"

namespace stride::app {

enum class RunEnd {
  kRobotShutdown,  // the backend said it shuts down (the simulator finished): one damping command sent
  kStaleState,     // no state in time: safe state latched
  kStopRequested,  // *stop became non-zero (SIGINT / SIGTERM): one damping command sent
  kLinkError,      // the HAL link failed (hal::HalStatus::kError): damping sent, safe state latched
};
const char* ToString(RunEnd end);

// The loop's timing over every Run (see the top of this file).
struct TickTiming {
  bool clock_paced = false;              // the last Run's backend was real time
  common::DurationHistogram period_us;   // between consecutive wake-ups (lock-step: states)
  common::DurationHistogram latency_us;  // slot to wake-up (clock-paced ticks)
  common::DurationHistogram read_us;     // ReadState: waiting for the state, or the bus round trip
  std::uint64_t pacing_overruns = 0;     // slots skipped
  ThreadSchedule control_thread;         // as the kernel reported it at the last Run's start
};

struct RunReport {
  RunEnd end = RunEnd::kRobotShutdown;
  int stop_signal = 0;  // the value *stop had, for kStopRequested
  std::uint64_t depth_frames_late = 0;
  std::uint64_t depth_frames_without_estimate = 0;   // older than the estimate history: dropped
  std::uint64_t depth_frames_ahead_of_estimate = 0;  // newer than the newest estimate + 5 ms: fused at it
  std::vector<double> tick_us;                       // wall time of each Tick() [us], up to the reserved size
  TickTiming timing;
};

class ControllerRuntime {
 public:
  // `root`: folder the config's model and module paths are relative to. With a
  // non-empty `timeline` or a `channel` the locomotion pipeline runs (see ControlLoop).
  // The model and the channel must outlive the runtime.
  ControllerRuntime(const ControllerConfig& config, const model::RobotModel& model, const std::string& root,
                    command::CommandTimeline timeline, command::CommandChannel* channel);
  ~ControllerRuntime();

  // Drives `robot` until it shuts down, the state goes stale, or `*stop` (may be null)
  // becomes non-zero; `stop` is read once per state (e.g. a sig_atomic_t set by a
  // signal handler).
  const RunReport& Run(hal::RobotInterface& robot, const volatile std::sig_atomic_t* stop);
  // Stops the planner and perception threads (if they run). Call before reading
  // statistics or writing the summary; the destructor calls it too.
  void Finish();

  // With perception.write_outputs and fused frames: processes the map once more and
  // writes the layer images and map.csv into `dir`.
  void WritePerceptionOutputs(const std::string& dir);
  // The walking logs of run_log.h (planner_footholds.csv, planner_plan.csv,
  // planner_support.csv, controller_ticks.csv, contact_events.csv) into `dir`, after
  // Finish; nothing of those without the locomotion pipeline. controller_timing.csv
  // (tick, WBC and planner cycle durations) always.
  void WriteLogs(const std::string& dir) const;
  // controller_summary.json in `dir` (atomically; after Finish): exit reason, tick and solver
  // statistics, the loop's timing and scheduling and the memory locked (VmLck), safety
  // counters, HAL link counters, perception counters, command-socket counters.
  void WriteSummary(const std::string& dir, const hal::RobotInterface& robot,
                    const command::ServerCounters& commands) const;

  const ControlLoop& loop() const { return *loop_; }
  ControlLoop& loop() { return *loop_; }
  const PerceptionPipeline& perception() const { return perception_; }
  // after Finish() (or in lock-step)
  const PerceptionWorkerStats& perception_worker_stats() const { return perception_worker_.stats(); }
  MapService& maps() { return maps_; }
  const RunReport& report() const { return report_; }

 private:
  void SendDampingCommand(hal::RobotInterface& robot);
  void Perceive(hal::RobotInterface& robot);
  // timing of the `run_tick`-th tick of this Run: ReadState called at `read_start_ns`
  // (clock-paced: the wake-up), the state in hand at `start_ns`
  void RecordTiming(std::int64_t read_start_ns, std::int64_t start_ns, std::uint64_t run_tick);
  void PublishTiming();

  ControllerConfig config_;
  std::unique_ptr<ControlLoop> loop_;
  PerceptionPipeline perception_;
  MapService maps_;
  PerceptionWorker perception_worker_;
  RunReport report_;
  hal::RobotState state_;
  hal::JointCommand command_;
  bool planner_thread_started_ = false;
  command::CommandChannel* channel_ = nullptr;
  TickPacer pacer_;
  std::int64_t previous_cycle_ns_ = -1;  // the previous cycle of this Run whose period counts
};

// Builds what a walking run builds (the locomotion pipeline with every module config
// and `timeline`, and the perception configuration), reading every file the same way,
// and starts nothing. Throws config::ConfigError / std::invalid_argument on bad input.
void CheckControllerConfiguration(const ControllerConfig& config, const model::RobotModel& model,
                                  const std::string& root, const command::CommandTimeline& timeline);

}  // namespace stride::app
