#include "sim/depth_render_thread.h"

#include <sys/resource.h>
#include <unistd.h>

#include <memory>
#include <stdexcept>

#include "sim/depth_camera.h"

namespace stride::sim {
namespace {
constexpr int kNiceIncrement = 5;  // the render thread's nice value above the process's
}  // namespace

DepthRenderThread::DepthRenderThread(mjModel* model, const scenario::DepthCameraOptions& options, std::uint32_t seed)
    : model_(model) {
  data_ = mj_makeData(model);
  if (!data_) throw std::runtime_error("depth render thread: cannot allocate mjData");
  thread_ = std::thread([this, model, options, seed] { Main(model, options, seed); });
  std::unique_lock lock(mutex_);
  wake_.wait(lock, [this] { return phase_ != Phase::kStarting; });
  if (error_) {
    lock.unlock();
    thread_.join();
    mj_deleteData(data_);
    std::rethrow_exception(error_);
  }
}

DepthRenderThread::~DepthRenderThread() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  mj_deleteData(data_);
}

void DepthRenderThread::Start(const mjData* data) {
  std::unique_lock lock(mutex_);
  // the thread is idle: the copy is ours until the frame is handed over
  mj_copyData(data_, model_, data);
  phase_ = Phase::kRendering;
  in_flight_ = true;
  lock.unlock();
  wake_.notify_all();
}

void DepthRenderThread::Wait(hal::DepthFrameHeader& header, std::vector<float>& pixels) {
  std::unique_lock lock(mutex_);
  wake_.wait(lock, [this] { return phase_ == Phase::kDone; });
  header = header_;
  pixels.swap(pixels_);
  phase_ = Phase::kIdle;
  in_flight_ = false;
}

void DepthRenderThread::Main(mjModel* model, const scenario::DepthCameraOptions& options, std::uint32_t seed) {
  // below the physics and the controller on a busy machine: the render may use what
  // they leave (it has until the frame's delivery; the frame does not depend on it)
  setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), getpriority(PRIO_PROCESS, 0) + kNiceIncrement);
  // the camera (and its GL context) lives and dies in this thread
  std::unique_ptr<DepthCamera> camera;
  {
    std::lock_guard lock(mutex_);
    try {
      camera = std::make_unique<DepthCamera>(model, options, seed);
      phase_ = Phase::kIdle;
    } catch (...) {
      error_ = std::current_exception();
      phase_ = Phase::kIdle;
    }
  }
  wake_.notify_all();
  if (!camera) return;
  std::vector<float> pixels;
  hal::DepthFrameHeader header;
  while (true) {
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return phase_ == Phase::kRendering || stop_; });
      if (stop_) break;
    }
    // data_ is this thread's while rendering (one frame in flight)
    camera->Capture(model_, data_, header, pixels);
    {
      std::lock_guard lock(mutex_);
      header_ = header;
      pixels_.swap(pixels);
      phase_ = Phase::kDone;
    }
    wake_.notify_all();
  }
}

}  // namespace stride::sim
