// The HAL contracts: what the robot (or stride-sim) reports and what it is commanded.
// Plain, trivially copyable, fixed-size structs: they go through shared memory as
// they are, so no pointers, no std::string, no heap. Units SI; frames in names.
// Joint order everywhere: LF, RF, LH, RH x (HAA, HFE, KFE), see kJointNames.
#pragma once

#include <array>
#include <cstdint>
#include <type_traits>

namespace stride::hal {

inline constexpr int kNumLegs = 4;
inline constexpr int kJointsPerLeg = 3;
inline constexpr int kNumJoints = kNumLegs * kJointsPerLeg;

inline constexpr std::array<const char*, kNumLegs> kLegNames = {"LF", "RF", "LH", "RH"};
inline constexpr std::array<const char*, kNumJoints> kJointNames = {"LF_HAA", "LF_HFE", "LF_KFE", "RF_HAA",
                                                                    "RF_HFE", "RF_KFE", "LH_HAA", "LH_HFE",
                                                                    "LH_KFE", "RH_HAA", "RH_HFE", "RH_KFE"};

using JointVector = std::array<double, kNumJoints>;

// What a drive does with its command (modelled on the ANYdrive modes). The byte comes
// through shared memory (or a fieldbus): any other value is possible there, and a drive
// rejects it (damping, DriveStatus::kCommandRejected).
enum class DriveMode : std::uint8_t {
  kDisabled = 0,  // zero torque
  kDamping = 1,   // tau = -kd_safe * qd (the watchdog and the safe state use this)
  kPdTorque = 2,  // tau = tau_ff + kp (q* - q) + kd (qd* - qd)
};
bool IsKnown(DriveMode mode);

// Drive-reported status per joint.
enum class DriveStatus : std::uint8_t {
  kOk = 0,
  kWatchdogDamping = 1,  // command older than the watchdog timeout: the drive damps
  kTorqueLimited = 2,    // the commanded torque was clipped this period
  kCommandRejected = 3,  // the command's mode byte is not a DriveMode: the drive damps
  kDriveFault = 4,       // the drive reports FAULT (CiA 402): no torque until a fault reset
  kNoData = 5,           // no fresh reading from the bus this period: the values are the last good ones
};

struct ImuReading {
  std::array<double, 4> quat_world_imu{1, 0, 0, 0};  // w x y z, from the IMU's attitude filter (all 0: none)
  std::array<double, 3> gyro_imu{};                  // rad/s, in the IMU frame
  std::array<double, 3> accel_imu{};                 // m/s^2 specific force, IMU frame
};

// Simulator truth; never available on the robot (valid == false there). The
// controller may use it only behind its estimator interface.
struct GroundTruth {
  std::uint8_t valid = 0;
  std::array<double, 3> p_world_base{};
  std::array<double, 4> quat_world_base{1, 0, 0, 0};  // w x y z
  std::array<double, 3> v_world_base{};               // m/s, linear velocity of the base origin
  std::array<double, 3> omega_base{};                 // rad/s, angular velocity in the base frame
  std::array<std::uint8_t, kNumLegs> foot_contact{};
  std::array<double, kNumLegs> foot_normal_force{};  // N
};

struct RobotState {
  std::uint64_t sequence = 0;  // increments with every published state
  std::int64_t stamp_ns = 0;   // time of the measurement (sim: simulated time)
  JointVector q{};             // rad
  JointVector qd{};            // rad/s
  JointVector tau{};           // N m, measured (sim: applied) joint torque
  std::array<DriveStatus, kNumJoints> drive_status{};
  ImuReading imu;
  GroundTruth truth;
};

struct JointCommand {
  std::uint64_t sequence = 0;        // increments with every command
  std::uint64_t state_sequence = 0;  // the RobotState this command answers
  std::array<DriveMode, kNumJoints> mode{};
  JointVector q_des{};   // rad
  JointVector qd_des{};  // rad/s
  JointVector tau_ff{};  // N m
  JointVector kp{};      // N m / rad
  JointVector kd{};      // N m s / rad
};

// Depth stream: the header of one frame; the pixels travel beside it (a ring of slots
// in the transport). Planar depth in metres along the optical axis, row-major, top row
// first; 0 = no measurement. Optical frame: x right, y down, z forward.
inline constexpr int kMaxDepthWidth = 848;
inline constexpr int kMaxDepthHeight = 480;
inline constexpr int kMaxDepthPixels = kMaxDepthWidth * kMaxDepthHeight;

enum class DepthModel : std::uint8_t { kIdeal = 0, kStereoNoise = 1, kSgbm = 2 };
const char* ToString(DepthModel model);  // "ideal" | "stereo_noise" | "sgbm"

struct DepthFrameHeader {
  std::uint64_t sequence = 0;                          // 1, 2, ... per rendered frame
  std::int64_t stamp_ns = 0;                           // time of the exposure (sim: simulated time)
  std::int32_t width = 0, height = 0;                  // px
  double fx = 0, fy = 0, cx = 0, cy = 0;               // px, pinhole; pixel centres at integers
  std::array<double, 3> p_base_camera{};               // m, calibrated extrinsics of the optical frame
  std::array<double, 4> quat_base_camera{1, 0, 0, 0};  // w x y z, base -> optical frame
  DepthModel model = DepthModel::kIdeal;
  // simulator truth of the camera pose (valid only in sim; for evaluation, never fusion)
  std::uint8_t truth_valid = 0;
  std::array<double, 3> p_world_camera_truth{};
  std::array<double, 4> quat_world_camera_truth{1, 0, 0, 0};
};

static_assert(std::is_trivially_copyable_v<RobotState>);
static_assert(std::is_trivially_copyable_v<JointCommand>);
static_assert(std::is_trivially_copyable_v<DepthFrameHeader>);

// A command that puts every joint into damping: the safe state.
JointCommand MakeDampingCommand(std::uint64_t sequence, std::uint64_t state_sequence, double kd);

// True when every joint's mode is a known DriveMode.
bool HasKnownModes(const JointCommand& command);

// True when every number in the state / command is finite.
bool IsFinite(const RobotState& state);
bool IsFinite(const JointCommand& command);

}  // namespace stride::hal
