#include "sim/video_recorder.h"

#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace stride::sim {

VideoRecorder::VideoRecorder(const mjModel* model, mjData* data, const std::string& path,
                             const scenario::VideoOptions& options)
    : renderer_(model),
      camera_(model, options),
      path_(path),
      temp_path_(path + ".partial.mp4"),
      width_(options.width),
      height_(options.height),
      period_s_(1.0 / options.fps),
      rgb_(static_cast<size_t>(options.width) * options.height * 3) {
  writer_.open(temp_path_, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), options.fps, cv::Size(width_, height_));
  if (!writer_.isOpened()) throw std::runtime_error(path + ": cannot open the MP4 video writer");
  camera_.Reset(data);
  // the first render compiles llvmpipe's shaders (about a second): do it before the
  // run starts so the controller never sees a stalled simulator
  renderer_.Render(model, data, camera_.mutable_camera(), width_, height_, rgb_.data(), nullptr);
}

void VideoRecorder::MaybeCapture(const mjModel* model, mjData* data) {
  if (!FrameDue(data->time)) return;
  Capture(model, data);
  next_frame_s_ += period_s_;
}

void VideoRecorder::Capture(const mjModel* model, mjData* data) {
  camera_.Follow(data);
  std::function<void(mjvScene*)> decorate;
  if (decorate_) decorate = [&](mjvScene* scene) { decorate_(data, scene); };
  renderer_.Render(model, data, camera_.mutable_camera(), width_, height_, rgb_.data(), nullptr, decorate);
  if (annotate_) annotate_(rgb_.data(), width_, height_);
  const cv::Mat rgb(height_, width_, CV_8UC3, rgb_.data());
  cv::cvtColor(rgb, bgr_, cv::COLOR_RGB2BGR);
  writer_.write(bgr_);
  ++frames_;
}

void VideoRecorder::Finish() {
  writer_.release();
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    throw std::runtime_error(path_ + ": cannot move the finished video into place");
  }
}

}  // namespace stride::sim
