#include "hal/ethercat/ethercat_robot.h"

#include <time.h>

#include <cerrno>
#include <cmath>
#include <limits>

#include "hal/ethercat/drive_pdo.h"
#include "hal/ethercat/raw_socket_link.h"
#include "hal/shm_transport.h"

namespace stride::hal::ethercat {
namespace {

int ErrnoOf(CycleResult result, int link_errno) {
  switch (result) {
    case CycleResult::kOk: return 0;
    case CycleResult::kLinkDown: return ENETDOWN;
    case CycleResult::kLinkError: return link_errno != 0 ? link_errno : EIO;
    case CycleResult::kLost: return ETIMEDOUT;
    case CycleResult::kCorrupted: return EBADMSG;
    case CycleResult::kWrongWkc: return EPROTO;
    case CycleResult::kSlaveNotOp: return EREMOTEIO;
  }
  return EIO;
}

// lock-step: a cycle waits as long as the emulated plant needs for its period
MasterTiming TimingOf(const BusConfig& config, const EthercatOptions& options) {
  MasterTiming timing = config.timing();
  if (options.lockstep) timing.frame_timeout_ns = options.lockstep_frame_timeout_ns;
  return timing;
}

}  // namespace

EthercatRobot::EthercatRobot(std::unique_ptr<FrameLink> link, const BusConfig& config, const EthercatOptions& options)
    : link_(std::move(link)),
      config_(config),
      options_(options),
      master_(*link_, config.specs(), TimingOf(config, options)) {
  joint_slave_.fill(-1);
  for (int n = 0; n < static_cast<int>(config_.slaves.size()); ++n) {
    const BusSlaveConfig& s = config_.slaves[n];
    if (s.type == SlaveType::kDrive) joint_slave_[s.joint] = n;
    if (s.type == SlaveType::kImu) imu_slave_ = n;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    if (joint_slave_[j] < 0) throw BringUpError(std::string("the bus config has no drive for joint ") + kJointNames[j]);
  }
  if (imu_slave_ < 0) throw BringUpError("the bus config has no IMU");
  controlwords_.fill(cia402::kCwDisableVoltage);
  WriteOutputs(MakeDampingCommand(0, 0, options_.kd_damping));
}

EthercatRobot::~EthercatRobot() {
  if (!brought_up_ || (side_channel_ && side_channel_->shutdown_signalled())) return;
  master_.Exchange();
}

void EthercatRobot::BringUp() {
  master_.BringUp();
  // enable the drives: a few cycles of the CiA 402 walk with damping commanded
  RobotState state;
  for (int cycle = 0; cycle < 20; ++cycle) {
    if (master_.Exchange() == CycleResult::kOk) Decode(state);
    bool all = true;
    for (const auto& e : enablers_) all = all && e.enabled();
    if (all) break;
  }
  for (int j = 0; j < kNumJoints; ++j) {
    if (!enablers_[j].enabled()) {
      throw BringUpError(std::string("drive ") + kJointNames[j] + " (slave " + std::to_string(joint_slave_[j]) +
                         ") did not reach operation enabled: it reports '" + cia402::ToString(enablers_[j].state()) +
                         "'");
    }
  }
  held_ = state;
  stale_cycles_ = 0;
  pacing_started_ = false;
  brought_up_ = true;
}

void EthercatRobot::Decode(RobotState& state) {
  state.stamp_ns = options_.stamps == StampClock::kDistributedClock ? master_.system_time_ns() : MonotonicNowNs();
  for (int j = 0; j < kNumJoints; ++j) {
    const int slave = joint_slave_[j];
    const BusSlaveConfig& c = config_.slaves[slave];
    const DriveInputs in = DecodeDriveInputs(master_.inputs(slave));
    state.q[j] = c.sign * in.q + c.offset_rad;
    state.qd[j] = c.sign * in.qd;
    state.tau[j] = c.sign * in.tau;
    controlwords_[j] = enablers_[j].Next(in.statusword);
    WriteU16(master_.outputs(slave), controlwords_[j]);
    const bool known = in.drive_status <= static_cast<std::uint8_t>(DriveStatus::kNoData);
    state.drive_status[j] = enablers_[j].faulted() ? DriveStatus::kDriveFault
                            : known                ? static_cast<DriveStatus>(in.drive_status)
                                                   : DriveStatus::kDriveFault;
  }
  const ImuInputs imu = DecodeImuInputs(master_.inputs(imu_slave_));
  const bool valid = (imu.status & kImuStatusValid) != 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 4; ++i) state.imu.quat_world_imu[i] = valid ? imu.quat_world_imu[i] : nan;
  for (int i = 0; i < 3; ++i) state.imu.gyro_imu[i] = valid ? imu.gyro_imu[i] : nan;
  for (int i = 0; i < 3; ++i) state.imu.accel_imu[i] = valid ? imu.accel_imu[i] : nan;
  state.truth = GroundTruth{};
}

void EthercatRobot::Pace() {
  if (options_.lockstep || options_.period_ns <= 0) return;
  const std::int64_t now = MonotonicNowNs();
  if (!pacing_started_) {
    // the first cycle of the loop sets the phase (bring-up ended some time before)
    pacing_started_ = true;
    next_wake_ns_ = now;
    return;
  }
  next_wake_ns_ += options_.period_ns;
  if (now > next_wake_ns_ + options_.period_ns) {
    ++overruns_;
    next_wake_ns_ = now;  // resynchronise instead of bursting to catch up
    return;
  }
  timespec wake{static_cast<time_t>(next_wake_ns_ / 1000000000), static_cast<long>(next_wake_ns_ % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &wake, nullptr) == EINTR) {
  }
}

HalStatus EthercatRobot::ReadState(RobotState& state, std::int64_t) {
  // the simulator ended the session: no further cycle (nobody would answer it)
  if (side_channel_ && side_channel_->shutdown_signalled()) return HalStatus::kShutdown;
  Pace();
  const CycleResult result = master_.Exchange();
  if (result == CycleResult::kOk) {
    Decode(held_);
    held_.sequence = ++sequence_;
    state = held_;
    return HalStatus::kOk;
  }
  // the simulator ended the session while the frame was under way
  if (side_channel_ && side_channel_->shutdown_signalled()) return HalStatus::kShutdown;
  last_errno_ = ErrnoOf(result, link_->error_number());
  ++stale_cycles_;
  if (master_.consecutive_misses() >= config_.max_consecutive_misses) return HalStatus::kError;
  // inputs stale: the last good values, with their own stamp, marked as no data
  state = held_;
  state.sequence = ++sequence_;
  state.drive_status.fill(DriveStatus::kNoData);
  return HalStatus::kOk;
}

void EthercatRobot::WriteOutputs(const JointCommand& command) {
  for (int j = 0; j < kNumJoints; ++j) {
    const int slave = joint_slave_[j];
    const BusSlaveConfig& c = config_.slaves[slave];
    DriveOutputs out;
    out.controlword = controlwords_[j];
    out.mode = static_cast<std::uint8_t>(command.mode[j]);
    out.q_des = static_cast<float>((command.q_des[j] - c.offset_rad) * c.sign);
    out.qd_des = static_cast<float>(command.qd_des[j] * c.sign);
    out.tau_ff = static_cast<float>(command.tau_ff[j] * c.sign);
    out.kp = static_cast<float>(command.kp[j]);
    out.kd = static_cast<float>(command.kd[j]);
    Encode(out, master_.outputs(slave));
  }
}

void EthercatRobot::WriteCommand(const JointCommand& command) {
  if (HasKnownModes(command) && IsFinite(command)) {
    WriteOutputs(command);
    return;
  }
  ++commands_blocked_;
  WriteOutputs(MakeDampingCommand(command.sequence, command.state_sequence, options_.kd_damping));
}

bool EthercatRobot::ReadDepthFrame(DepthFrameHeader& header, float* pixels) {
  return side_channel_ && side_channel_->ReadLatestDepthFrame(header, pixels, depth_frames_dropped_);
}

void EthercatRobot::RequestFaultReset() {
  for (auto& e : enablers_) {
    if (e.faulted()) e.RequestFaultReset();
  }
}

HalCounters EthercatRobot::counters() const {
  const MasterCounters& m = master_.counters();
  HalCounters c;
  c.link_errors =
      m.lost_frames + m.corrupted_frames + m.wkc_errors + m.slave_state_errors + m.link_down + m.link_errors;
  c.commands_blocked = commands_blocked_;
  return c;
}

EthercatCounters EthercatRobot::ethercat_counters() const {
  EthercatCounters c;
  c.bus = master_.counters();
  c.stale_cycles = stale_cycles_;
  for (const auto& e : enablers_) c.drive_faults += e.faults();
  c.overruns = overruns_;
  return c;
}

std::unique_ptr<EthercatRobot> OpenEthercatRobot(const std::string& interface_name, const std::string& bus_config_path,
                                                 const EthercatOptions& options) {
  const BusConfig config = LoadBusConfig(bus_config_path);
  EthercatOptions effective = options;
  std::unique_ptr<ShmClient> side_channel;
  if (!options.sim_side_channel.empty()) {
    side_channel = ShmClient::Open(options.sim_side_channel, options.connect_timeout_s);
    effective.lockstep = side_channel->mode() == SyncMode::kLockstep;
    effective.stamps = StampClock::kDistributedClock;
  }
  auto robot = std::make_unique<EthercatRobot>(std::make_unique<RawSocketLink>(interface_name), config, effective);
  if (side_channel) robot->AttachSimSideChannel(std::move(side_channel));
  robot->BringUp();
  return robot;
}

}  // namespace stride::hal::ethercat
