// The depth camera (sim/depth_camera.h) in a second thread, so that the physics goes on
// while a frame renders (OSMesa on the CPU: milliseconds per frame).
//
// Start(data) copies the world's state at the exposure (mj_copyData into the thread's
// own mjData) and wakes the thread, which renders and converts the frame of that state
// exactly as DepthCamera::Capture does in the loop; Wait() returns it, waiting only if
// the thread is not done yet. The frame depends on the copied state alone, and the
// caller decides when it goes out (a fixed number of control periods after the
// exposure): lock-step runs stay deterministic, whatever the thread's timing.
//
// The thread owns the DepthCamera: its OSMesa context is made current in the thread
// that renders (a context is current in one thread at a time). The constructor waits
// for the camera to be made in the thread and rethrows its error (std::runtime_error).
// The model is shared read-only with the physics: nothing may change it while a frame
// renders. One frame in flight: Start() only after the previous Wait(). Not real-time
// code (it is the simulator's).
#pragma once

#include <mujoco/mujoco.h>

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "hal/robot_types.h"
#include "scenarios/parser/scenario.h"

namespace stride::sim {

class DepthRenderThread {
 public:
  // Makes the DepthCamera (which sets the model's depth camera field of view) in the
  // thread; throws what its constructor throws.
  DepthRenderThread(mjModel* model, const scenario::DepthCameraOptions& options, std::uint32_t seed);
  ~DepthRenderThread();
  DepthRenderThread(const DepthRenderThread&) = delete;
  DepthRenderThread& operator=(const DepthRenderThread&) = delete;

  // Renders the frame of `data`'s state in the thread (the state is copied now).
  void Start(const mjData* data);
  // The frame of the last Start(), once it is rendered.
  void Wait(hal::DepthFrameHeader& header, std::vector<float>& pixels);
  bool in_flight() const { return in_flight_; }

 private:
  void Main(mjModel* model, const scenario::DepthCameraOptions& options, std::uint32_t seed);

  const mjModel* model_;
  mjData* data_ = nullptr;  // the exposure's state, the thread's while a frame renders
  std::mutex mutex_;
  std::condition_variable wake_;
  enum class Phase { kStarting, kIdle, kRendering, kDone } phase_ = Phase::kStarting;
  bool stop_ = false;
  std::exception_ptr error_;
  bool in_flight_ = false;  // Start() without its Wait() yet (caller's thread only)
  hal::DepthFrameHeader header_;
  std::vector<float> pixels_;
  std::thread thread_;
};

}  // namespace stride::sim
