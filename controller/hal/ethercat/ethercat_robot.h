// The `ethercat` HAL backend: hal::RobotInterface over the EtherCAT master, the drives
// (drive_pdo.h) and the IMU slave of a bus configuration (bus_config.h).
//
// Units and frames are the HAL's: q_joint = sign * q_drive + offset_rad, qd and tau
// scale by sign; commands are mapped back the same way. Ground truth is never valid.
// Depth frames do not come over EtherCAT: ReadDepthFrame returns false, unless stride-sim's
// side channel is attached (below).
//
// Cycle: ReadState performs one bus cycle (one LRW): it carries out the outputs of the
// previous WriteCommand (and each drive's CiA 402 controlword) and brings in the
// inputs; WriteCommand only fills the output image. ReadState's `timeout_ns` is not
// used: one cycle is bounded by the bus config's frame timeout (lock-step:
// `lockstep_frame_timeout_ns`). Real-time mode paces ReadState on CLOCK_MONOTONIC with
// clock_nanosleep(TIMER_ABSTIME) at `period_ns`; lock-step mode (tests, an emulated bus
// whose plant advances one period per cycle) runs a cycle per call at once.
// stamp_ns: the host's CLOCK_MONOTONIC when the answer came (StampClock::kHost), or the
// distributed-clock system time the cycle read from the first slave
// (StampClock::kDistributedClock: stride-sim's slaves run it on simulated time).
//
// stride-sim's side channel (AttachSimSideChannel, `--hal ethercat --shm NAME`): the
// simulator's shared-memory segment (hal/shm_transport.h) brings what has no place on a
// robot's EtherCAT bus: the depth frames (on the robot a camera of its own) and the end
// of the session (the simulator finished: ReadState returns kShutdown). State and
// commands never go through it.
//
// Fault policy (issue 13 item 5):
// - a cycle without fresh inputs (lost / late / corrupted frame, wrong working counter,
//   a slave not in OP, link down) returns kOk with the last good values, their old
//   stamp_ns and drive_status kNoData on every joint, and is counted;
// - `max_consecutive_misses` such cycles in a row return kError (the controller then
//   latches damping and stops); error_number() names the last cause as an errno;
// - a drive reporting FAULT gets drive_status kDriveFault and is held disabled until
//   RequestFaultReset() (never reset automatically); faults are counted;
// - commands with an unknown mode or a non-finite number go out as damping, counted
//   in HalCounters::commands_blocked;
// - an IMU reading without its valid bit is reported as NaN (the safety layer trips).
// ReadState, WriteCommand and RequestFaultReset are real-time safe (no allocation,
// no lock, no throw); construction and BringUp are not.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "hal/ethercat/bus_config.h"
#include "hal/ethercat/drive_enabler.h"
#include "hal/ethercat/frame_link.h"
#include "hal/ethercat/master.h"
#include "hal/robot_interface.h"
#include "hal/shm_transport.h"

namespace stride::hal::ethercat {

enum class StampClock { kHost, kDistributedClock };

struct EthercatOptions {
  bool lockstep = false;             // true: no pacing, one cycle per ReadState
  std::int64_t period_ns = 2500000;  // real-time mode: the control period (400 Hz)
  double kd_damping = 2.0;           // N m s/rad: the damping sent in place of a bad command
  // ns, lock-step: how long a cycle waits for its answer (the emulated bus's plant steps
  // inside the frame); replaces the bus config's frame timeout
  std::int64_t lockstep_frame_timeout_ns = 1000000000;
  StampClock stamps = StampClock::kHost;
  // OpenEthercatRobot: non-empty: attach stride-sim's side channel of this shared-memory
  // name (waiting up to connect_timeout_s for it); lock-step then follows the segment's
  // mode and the stamps are the distributed clock
  std::string sim_side_channel;
  double connect_timeout_s = 10.0;  // s
};

struct EthercatCounters {
  MasterCounters bus;
  std::uint64_t stale_cycles = 0;  // ReadState calls answered with held inputs
  std::uint64_t drive_faults = 0;  // FAULT occurrences over all drives
  std::uint64_t overruns = 0;      // real-time mode: a cycle started more than a period late
};

class EthercatRobot final : public RobotInterface {
 public:
  // Takes the link; BringUp must be called (and succeed) before ReadState.
  EthercatRobot(std::unique_ptr<FrameLink> link, const BusConfig& config, const EthercatOptions& options);
  // The outputs written last (the runtime's final damping command) go out in one more
  // cycle, so the drives damp at once rather than after their watchdog; not when the
  // bus never came up or stride-sim ended the session (nobody would answer).
  ~EthercatRobot() override;

  // Brings the bus to OP (Master::BringUp), then enables every drive (CiA 402).
  // Throws BringUpError.
  void BringUp();

  // stride-sim's segment as the side channel (see above); before BringUp.
  void AttachSimSideChannel(std::unique_ptr<ShmClient> side_channel) { side_channel_ = std::move(side_channel); }

  HalStatus ReadState(RobotState& state, std::int64_t timeout_ns) override;
  void WriteCommand(const JointCommand& command) override;
  bool ReadDepthFrame(DepthFrameHeader& header, float* pixels) override;
  std::uint64_t depth_frames_dropped() const override { return depth_frames_dropped_; }
  bool is_lockstep() const override { return options_.lockstep; }
  const char* name() const override { return "ethercat"; }
  HalCounters counters() const override;
  int error_number() const override { return last_errno_; }

  // Sends a fault reset (one rising edge of controlword bit 7) to every drive in FAULT.
  void RequestFaultReset();

  EthercatCounters ethercat_counters() const;
  const DriveEnabler& enabler(int joint) const { return enablers_[joint]; }
  Master& master() { return master_; }

 private:
  void Decode(RobotState& state);
  void WriteOutputs(const JointCommand& command);
  void Pace();

  std::unique_ptr<FrameLink> link_;
  std::unique_ptr<ShmClient> side_channel_;
  std::uint64_t depth_frames_dropped_ = 0;
  BusConfig config_;
  EthercatOptions options_;
  Master master_;
  std::array<int, kNumJoints> joint_slave_{};
  std::array<DriveEnabler, kNumJoints> enablers_{};
  std::array<std::uint16_t, kNumJoints> controlwords_{};
  int imu_slave_ = -1;
  RobotState held_;  // the last good state
  std::uint64_t sequence_ = 0;
  std::uint64_t commands_blocked_ = 0;
  std::uint64_t stale_cycles_ = 0;
  std::uint64_t overruns_ = 0;
  int last_errno_ = 0;
  std::int64_t next_wake_ns_ = 0;
  bool pacing_started_ = false;
  bool brought_up_ = false;
};

// --hal ethercat: opens the raw socket on `interface_name`, loads the bus config,
// attaches options.sim_side_channel if it names one (see EthercatOptions), brings the bus
// up. Throws LinkError, BringUpError, HalError (the side channel) or config::ConfigError.
std::unique_ptr<EthercatRobot> OpenEthercatRobot(const std::string& interface_name, const std::string& bus_config_path,
                                                 const EthercatOptions& options);

}  // namespace stride::hal::ethercat
