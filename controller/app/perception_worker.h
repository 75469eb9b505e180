// Runs the perception pipeline (fuse -> process every n-th frame -> publish a map
// snapshot, app/map_service.h) on the depth frames the control thread hands over.
//
// Control thread: frame() is the slot to read the HAL's depth frame into and to fill
// with the state estimate at the frame's exposure time; Submit() hands it over.
// - Inline (lock-step, or before Start()): Submit() runs the pipeline on the frame at
//   once, in the calling thread, so the deterministic schedule stays as it was.
// - Threaded (real time, after Start()): Submit() publishes the slot through a
//   common::TripleBuffer and wakes the perception thread (an atomic notify); it never
//   waits, locks or allocates. The perception thread takes the newest frame; a frame
//   that was replaced before the thread took it (the thread was busy) is dropped and
//   counted. Stop() ends the thread (a frame still pending then counts as dropped).
// The worker owns no algorithm: the pipeline and the map service are wired in. The
// constructor allocates (three frame slots of hal::kMaxDepthPixels).
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

#include "app/map_service.h"
#include "app/perception_pipeline.h"
#include "common/triple_buffer.h"
#include "hal/robot_types.h"
#include "model/robot_model.h"

namespace stride::app {

// One depth frame with the state estimate at its time.
struct DepthJob {
  hal::DepthFrameHeader header;
  std::vector<float> pixels;           // hal::kMaxDepthPixels, sized by the worker
  estimation::TimedEstimate estimate;  // the state estimate at the frame's exposure
  std::uint64_t handoff = 0;           // 1, 2, ... per submitted frame
  std::int64_t submitted_ns = 0;       // monotonic clock at Submit()
};

struct PerceptionWorkerStats {
  std::uint64_t frames_submitted = 0;     // by the control thread
  std::uint64_t frames_taken = 0;         // run through the pipeline
  std::uint64_t frames_dropped_busy = 0;  // replaced before the perception thread took them
  std::uint64_t snapshots_published = 0;
  // per published snapshot: Submit() of its frame to the snapshot's publication [ms]
  // (fuse + process + publish, plus the wake-up in threaded mode); reserved, then full
  std::vector<double> frame_to_snapshot_ms;
};

class PerceptionWorker {
 public:
  PerceptionWorker(PerceptionPipeline& pipeline, MapService& maps);
  ~PerceptionWorker();
  PerceptionWorker(const PerceptionWorker&) = delete;
  PerceptionWorker& operator=(const PerceptionWorker&) = delete;

  // control thread: fill, then Submit()
  DepthJob& frame() { return jobs_.back(); }
  void Submit();

  void Start();  // starts the perception thread (no-op if it runs)
  void Stop();   // stops and joins it (no-op if none)
  bool threaded() const { return thread_.joinable(); }

  // read after Stop() (or in inline mode); the submit counter is the control thread's
  const PerceptionWorkerStats& stats() const { return stats_; }

 private:
  void Run(const DepthJob& job);  // fuse, maybe process, publish
  void ThreadMain();

  PerceptionPipeline& pipeline_;
  MapService& maps_;
  common::TripleBuffer<DepthJob> jobs_;
  std::atomic<std::uint32_t> wake_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
  PerceptionWorkerStats stats_;
};

}  // namespace stride::app
