// A chain of emulated ESCs that processes frames like a real EtherCAT segment: each
// datagram passes the slaves in order (the first slave first), and the last slave
// returns the frame to the master. Plugs into LoopbackLink (FrameProcessor) in
// process, or serves a raw socket (ServeOnce) on the far end of a veth pair.
//
// Time is injected: the bus's clock (CLOCK_MONOTONIC by default, or a test's manual
// clock) drives the sync-manager watchdogs and is the slaves' distributed-clock system
// time. Process does not allocate.
//
// Lock-step (a LockstepPlant set: stride-sim's physics): a cyclic frame, i.e. one that
// carries a logical read-write (the master's LRW over the process image), is where the
// plant's time advances. The frame is processed as usual (the devices take its outputs:
// a drive applies its command), then the plant advances one control period and sets
// its new time and measurements, then the frame's reads are taken again
// (EmulatedEsc::RefreshReads): the frame goes back with the inputs and the system time
// of the end of the period it commanded. That is the hand-over of the shared-memory
// lock-step (state -> command -> one period -> next state), through the real frames.
// Other frames (bring-up, --check-bus) do not move the plant.
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "hal/ethercat/bus_config.h"
#include "hal/ethercat/emulator/emulated_devices.h"
#include "hal/ethercat/emulator/emulated_esc.h"
#include "hal/ethercat/frame_link.h"
#include "hal/ethercat/loopback_link.h"

namespace stride::hal::ethercat::emulator {

class EmulatedBus;

// What stands behind a lock-step bus. AdvancePeriod is called from Process inside a
// cyclic frame, after the devices took its outputs: it advances the plant one control
// period with what each drive applies (EmulatedDrive::applied), then sets the bus's
// time (set_manual_time_ns) and the devices' new measurements. Must not allocate.
class LockstepPlant {
 public:
  virtual ~LockstepPlant() = default;
  virtual void AdvancePeriod(EmulatedBus& bus) = 0;
};

struct BusCounters {
  std::uint64_t frames = 0;
  std::uint64_t cyclic_frames = 0;      // frames with a logical read-write (the master's LRW)
  std::uint64_t lockstep_periods = 0;   // cyclic frames that advanced the plant
  std::uint64_t frames_dropped = 0;     // lost on purpose (fault knob)
  std::uint64_t frames_corrupted = 0;   // corrupted on purpose (fault knob)
  std::uint64_t frames_unparsable = 0;  // forwarded untouched
};

class EmulatedBus final : public FrameProcessor {
 public:
  EmulatedBus();

  // configuration (allocates)
  EmulatedDrive& AddDrive(const EscIdentity& identity, double kd_safe = 2.0);
  EmulatedImu& AddImu(const EscIdentity& identity);
  // stride's robot: 12 drives in hal joint order, then the IMU (13 slaves)
  static std::unique_ptr<EmulatedBus> MakeStrideRobot(double kd_safe = 2.0);
  // The slaves a bus config names, in its order, with its identities (revision 1;
  // serial 1000 + position for drives, 2000 for the IMU). `kd_safe` [N m s/rad]: the
  // drives' damping.
  static std::unique_ptr<EmulatedBus> MakeFromConfig(const BusConfig& config, double kd_safe = 2.0);

  // Lock-step: `plant` (not owned; null: none) advances one period per cyclic frame.
  void set_lockstep_plant(LockstepPlant* plant) { plant_ = plant; }

  bool Process(std::uint8_t* frame, std::size_t length) override;
  // runs the slaves' watchdogs without a frame (time passes, the master is silent)
  void Tick();

  // time: a manual clock for deterministic tests (else CLOCK_MONOTONIC)
  void set_manual_time_ns(std::int64_t now_ns) {
    manual_ = true;
    manual_now_ns_ = now_ns;
  }
  std::int64_t now_ns() const;

  // fault knobs
  void DropNextFrames(int count) { drop_frames_ = count; }
  // the next frame comes back with its first datagram's length field beyond the frame
  void CorruptNextFrame() { corrupt_next_ = true; }

  int size() const { return static_cast<int>(escs_.size()); }
  EmulatedEsc& esc(int n) { return *escs_[n]; }
  EmulatedDrive& drive(int n) { return *drives_[n]; }  // n-th drive in chain order
  EmulatedImu& imu() { return *imu_; }
  int drives() const { return static_cast<int>(drives_.size()); }
  const BusCounters& counters() const { return counters_; }

 private:
  std::vector<std::unique_ptr<EmulatedEsc>> escs_;
  std::vector<EmulatedDrive*> drives_;
  EmulatedImu* imu_ = nullptr;
  LockstepPlant* plant_ = nullptr;
  ParsedFrame parsed_;
  BusCounters counters_;
  bool manual_ = false;
  std::int64_t manual_now_ns_ = 0;
  int drop_frames_ = 0;
  bool corrupt_next_ = false;
};

// Serves `bus` on a link (the far end of a veth pair): receives one frame until
// `deadline_ns`, processes it and sends it back. Returns false on timeout or error.
bool ServeOnce(EmulatedBus& bus, FrameLink& link, std::int64_t deadline_ns);

}  // namespace stride::hal::ethercat::emulator
