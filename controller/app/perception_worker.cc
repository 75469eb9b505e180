#include "app/perception_worker.h"

#include "hal/shm_transport.h"

namespace stride::app {
namespace {
// latency samples kept: one per snapshot, 2^16 (3.6 h at 5 snapshots per second)
constexpr std::size_t kLatencySamples = std::size_t{1} << 16;
}  // namespace

PerceptionWorker::PerceptionWorker(PerceptionPipeline& pipeline, MapService& maps) : pipeline_(pipeline), maps_(maps) {
  // size the three slots (see MapService::Configure for the rounds)
  for (int round = 0; round < 3; ++round) {
    jobs_.back().pixels.assign(hal::kMaxDepthPixels, 0.0f);
    jobs_.Publish();
    jobs_.Acquire();
  }
  stats_.frame_to_snapshot_ms.reserve(kLatencySamples);
}

PerceptionWorker::~PerceptionWorker() { Stop(); }

void PerceptionWorker::Submit() {
  DepthJob& job = jobs_.back();
  job.handoff = ++stats_.frames_submitted;
  job.submitted_ns = hal::MonotonicNowNs();
  if (!thread_.joinable()) {
    ++stats_.frames_taken;
    Run(job);
    return;
  }
  jobs_.Publish();
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
}

void PerceptionWorker::Run(const DepthJob& job) {
  const std::uint64_t processed = pipeline_.stats().frames_processed;
  pipeline_.OnDepthFrame(job.header, job.pixels.data(), job.estimate);
  if (pipeline_.stats().frames_processed == processed) return;
  if (maps_.Publish(pipeline_.processor().layers(), pipeline_.last_process_status(),
                    pipeline_.map().last_timestamp()) == 0) {
    return;
  }
  ++stats_.snapshots_published;
  auto& latency = stats_.frame_to_snapshot_ms;
  if (latency.size() < latency.capacity()) {
    latency.push_back(static_cast<double>(hal::MonotonicNowNs() - job.submitted_ns) * 1e-6);
  }
}

void PerceptionWorker::ThreadMain() {
  while (true) {
    const std::uint32_t seen = wake_.load(std::memory_order_acquire);
    if (jobs_.Acquire()) {
      ++stats_.frames_taken;
      Run(jobs_.front());
      continue;  // a stop request still lets the pending frame through first
    }
    if (stop_.load(std::memory_order_acquire)) break;
    wake_.wait(seen, std::memory_order_acquire);
  }
}

void PerceptionWorker::Start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { ThreadMain(); });
}

void PerceptionWorker::Stop() {
  if (!thread_.joinable()) return;
  stop_.store(true, std::memory_order_release);
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();
  thread_.join();
  // every submitted frame was taken or replaced unread
  stats_.frames_dropped_busy = stats_.frames_submitted - stats_.frames_taken;
}

}  // namespace stride::app
