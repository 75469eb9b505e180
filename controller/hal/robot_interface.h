// The hardware abstraction layer as the controller sees it: one interface, several
// backends. `sim` talks to stride-sim over shared memory; `ethercat` (the ANYdrives
// over a raw-socket EtherCAT master) has the same interface and is not built yet.
//
// ReadState / WriteCommand are real-time safe: no allocation, no locks, no throw.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "hal/robot_types.h"
#include "hal/shm_transport.h"

namespace stride::hal {

enum class HalStatus { kOk, kTimeout, kShutdown };
const char* ToString(HalStatus status);

class RobotInterface {
 public:
  virtual ~RobotInterface() = default;
  // Blocks until a state newer than the last one arrives, at most `timeout_ns`.
  virtual HalStatus ReadState(RobotState& state, std::int64_t timeout_ns) = 0;
  virtual void WriteCommand(const JointCommand& command) = 0;
  // The newest depth frame if one arrived since the last call; never blocks. `pixels`
  // holds kMaxDepthPixels floats. Frames that were overwritten unread are counted.
  virtual bool ReadDepthFrame(DepthFrameHeader& header, float* pixels) = 0;
  virtual std::uint64_t depth_frames_dropped() const = 0;
  // Lock-step backends advance the world only when a command is written.
  virtual bool is_lockstep() const = 0;
  virtual const char* name() const = 0;
};

struct HalOptions {
  std::string backend = "sim";   // "sim" | "ethercat"
  std::string shm_name;          // sim: shared-memory name given by the runner
  double connect_timeout_s = 10.0;
};

// Throws HalError for an unknown or unavailable backend, or a failed connection.
std::unique_ptr<RobotInterface> MakeRobotInterface(const HalOptions& options);

}  // namespace stride::hal
