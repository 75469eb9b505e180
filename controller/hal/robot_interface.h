// The hardware abstraction layer as the controller sees it: one interface, several
// backends. `sim` talks to stride-sim over shared memory (MakeRobotInterface);
// `ethercat` (the ANYdrives and the IMU over the raw-socket EtherCAT master) is
// hal::ethercat::EthercatRobot in controller/hal/ethercat (it needs an interface and a
// bus config, so stride-controller opens it with OpenEthercatRobot).
//
// ReadState / WriteCommand are real-time safe: no allocation, no locks, no throw.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "hal/robot_types.h"
#include "hal/shm_transport.h"

namespace stride::hal {

// kShutdown: the robot side ended the session (the simulator finished); kError: the
// link itself failed (error_number() says why); either way the controller still sends
// one damping command and stops.
enum class HalStatus { kOk, kTimeout, kShutdown, kError };
const char* ToString(HalStatus status);

// Faults of the link, counted by the backend.
struct HalCounters {
  std::uint64_t link_errors = 0;       // failed waits / signals of the transport
  std::uint64_t commands_blocked = 0;  // commands with an unknown drive mode, sent as damping instead
};

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Blocks until a state newer than the last one arrives, at most `timeout_ns`.
  virtual HalStatus ReadState(RobotState& state, std::int64_t timeout_ns) = 0;
  // A command with a drive mode outside DriveMode is never sent: the backend sends the
  // damping command in its place and counts it (HalCounters::commands_blocked).
  virtual void WriteCommand(const JointCommand& command) = 0;
  // The newest depth frame if one arrived since the last call; never blocks. `pixels`
  // holds kMaxDepthPixels floats. Frames that were overwritten unread are counted.
  virtual bool ReadDepthFrame(DepthFrameHeader& header, float* pixels) = 0;
  virtual std::uint64_t depth_frames_dropped() const = 0;
  // Lock-step backends advance the world only when a command is written.
  virtual bool is_lockstep() const = 0;
  virtual const char* name() const = 0;
  virtual HalCounters counters() const { return {}; }
  // errno of the newest link error (0: none)
  virtual int error_number() const { return 0; }
};

struct HalOptions {
  std::string backend = "sim";  // "sim" | "ethercat"
  std::string shm_name;         // sim: shared-memory name given by the runner
  double connect_timeout_s = 10.0;
  // N m s/rad: the damping command sent in place of a command with an unknown drive
  // mode (the controller sets safety.kd_damping)
  double kd_damping = 2.0;
};

// Throws HalError for an unknown or unavailable backend, or a failed connection.
std::unique_ptr<RobotInterface> MakeRobotInterface(const HalOptions& options);

}  // namespace stride::hal
