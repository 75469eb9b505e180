#include "app/perception_pipeline.h"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace stride::app {
namespace {

constexpr double kThighRadius = 0.08;  // m, covers the thigh link and both drives
constexpr double kShankRadius = 0.04;  // m
constexpr double kFootRadius = 0.045;  // m

Eigen::Quaterniond Quat(const std::array<double, 4>& q) { return {q[0], q[1], q[2], q[3]}; }

}  // namespace

PerceptionPipeline::PerceptionPipeline(const perception::PerceptionConfig& config, int process_every_n_frames,
                                       double forward_offset_m, const model::RobotModel& model)
    : model_(model),
      data_(model),
      process_every_n_frames_(std::max(1, process_every_n_frames)),
      forward_offset_m_(forward_offset_m) {
  map_.Configure(config.elevation_map);
  processor_.Configure(config.map_processing, config.elevation_map);
  drift_.Configure(config.map_drift_correction);
  drift_log_.reserve(kDriftLogCapacity);
}

void PerceptionPipeline::UpdateLegCapsules() {
  for (int l = 0; l < hal::kNumLegs; ++l) {
    const Eigen::Vector3d hfe = model::ThighOrigin(model_, data_, l);
    const Eigen::Vector3d kfe = model::ShankOrigin(model_, data_, l);
    const Eigen::Vector3d foot = model::FootPosition(model_, data_, l);
    legs_[3 * l] = {hfe, kfe, kThighRadius};
    legs_[3 * l + 1] = {kfe, foot, kShankRadius};
    legs_[3 * l + 2] = {foot, foot, kFootRadius};
  }
}

Eigen::Matrix<double, 6, 6> CameraPoseCovariance(const Eigen::Matrix3d& R_odom_base,
                                                 const Eigen::Vector3d& p_base_camera,
                                                 const Eigen::Matrix3d& theta_base) {
  const Eigen::Vector3d r = R_odom_base * p_base_camera;
  Eigen::Matrix<double, 6, 3> J;
  J.topRows<3>() << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;  // -[r]x
  J.bottomRows<3>().setIdentity();
  const Eigen::Matrix3d sigma_phi = R_odom_base * theta_base * R_odom_base.transpose();
  return J * sigma_phi * J.transpose();
}

perception::MotionUncertainty MotionUncertaintyBetween(const estimation::BaseCovariance& before,
                                                       const Eigen::Matrix3d& R_odom_base_before,
                                                       const estimation::BaseCovariance& after,
                                                       const Eigen::Matrix3d& R_odom_base_after) {
  const Eigen::Matrix3d dp = after.p_world_base - before.p_world_base;
  // yaw: the variance of the rotation about odom z, e_z^T R Sigma_theta R^T e_z
  const auto yaw_variance = [](const Eigen::Matrix3d& R, const Eigen::Matrix3d& theta) {
    const Eigen::Vector3d axis = R.row(2).transpose();  // R^T e_z
    return axis.dot(theta * axis);
  };
  perception::MotionUncertainty m;
  m.translation_xy_variance_m2 = std::max(0.0, 0.5 * (dp(0, 0) + dp(1, 1)));
  m.translation_z_variance_m2 = std::max(0.0, dp(2, 2));
  m.yaw_variance_rad2 = std::max(
      0.0, yaw_variance(R_odom_base_after, after.theta_base) - yaw_variance(R_odom_base_before, before.theta_base));
  return m;
}

void PerceptionPipeline::OnDepthFrame(const hal::DepthFrameHeader& h, const float* pixels,
                                      const estimation::TimedEstimate& estimate) {
  if (h.width <= 0 || h.height <= 0 || h.width > hal::kMaxDepthWidth || h.height > hal::kMaxDepthHeight) {
    ++stats_.frames_rejected;
    return;
  }
  const model::BaseState& base = estimate.base;
  model::SetState(model_, data_, base, estimate.q, model::Vector12::Zero());
  UpdateLegCapsules();
  // T_odom_camera = T_odom_base (estimate) * T_base_camera (calibration)
  Eigen::Isometry3d T_odom_base = Eigen::Isometry3d::Identity();
  T_odom_base.linear() = Eigen::Quaterniond(base.quat_world_base[0], base.quat_world_base[1], base.quat_world_base[2],
                                            base.quat_world_base[3])
                             .normalized()
                             .toRotationMatrix();
  T_odom_base.translation() = base.p_world_base;
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
  T_base_camera.linear() = Quat(h.quat_base_camera).normalized().toRotationMatrix();
  T_base_camera.translation() = Eigen::Vector3d(h.p_base_camera[0], h.p_base_camera[1], h.p_base_camera[2]);

  perception::DepthFrameInput in;
  in.depth = {pixels, h.width, h.height, h.width};
  in.intrinsics.width = h.width;
  in.intrinsics.height = h.height;
  in.intrinsics.fx = h.fx;
  in.intrinsics.fy = h.fy;
  in.intrinsics.cx = h.cx;
  in.intrinsics.cy = h.cy;
  in.timestamp_s = h.stamp_ns * 1e-9;
  in.camera.T_odom_camera = T_odom_base * T_base_camera;
  if (estimate.has_covariance) {
    in.camera.covariance =
        CameraPoseCovariance(T_odom_base.linear(), T_base_camera.translation(), estimate.covariance.theta_base);
  }
  in.body_capsules = legs_;

  // the window is centred ahead of the robot, where the camera looks and the feet go
  const Eigen::Vector3d forward = T_odom_base.linear().col(0).cwiseProduct(Eigen::Vector3d(1, 1, 0)).normalized();
  p_map_center_ = base.p_world_base + forward_offset_m_ * forward;
  map_.Move(p_map_center_);
  // the drift since the previous frame into the cells already in the map
  if (estimate.has_covariance && have_previous_covariance_) {
    const perception::MotionUncertainty motion = MotionUncertaintyBetween(previous_covariance_, previous_R_odom_base_,
                                                                          estimate.covariance, T_odom_base.linear());
    map_.AddMotionUncertainty(motion);
    ++stats_.motion_updates;
    stats_.motion_variance_z_m2 += motion.translation_z_variance_m2;
    stats_.motion_variance_xy_m2 += motion.translation_xy_variance_m2;
    stats_.motion_variance_yaw_rad2 += motion.yaw_variance_rad2;
  }
  // the map's height at the stance feet against their estimated height
  std::array<Eigen::Vector3d, perception::kDriftFeet> p_contact;
  const double foot_radius = model::FootRadius(model_);
  for (int l = 0; l < perception::kDriftFeet; ++l) {
    p_contact[l] = model::FootPosition(model_, data_, l) - Eigen::Vector3d(0.0, 0.0, foot_radius);
  }
  const perception::MapDriftUpdate drift = drift_.Update(map_, p_contact, estimate.stance_mask, h.stamp_ns * 1e-9);
  if (drift_log_.size() < drift_log_.capacity()) {
    drift_log_.push_back({h.stamp_ns * 1e-9, drift.residual_m, drift.foot, drift.feet_used, drift.mean_residual_m,
                          drift.shift_m, drift.offset_m});
  } else {
    ++drift_log_dropped_;
  }
  have_previous_covariance_ = estimate.has_covariance;
  previous_covariance_ = estimate.covariance;
  previous_R_odom_base_ = T_odom_base.linear();
  const perception::FuseStatus status = map_.Fuse(in);
  if (status.code != perception::FuseCode::kOk) {
    ++stats_.frames_rejected;
    return;
  }
  ++stats_.frames_fused;
  stats_.points_self_filtered += status.dropped_self;
  if (stats_.frames_fused % process_every_n_frames_ == 0) ProcessNow();
}

void PerceptionPipeline::ProcessNow() {
  const perception::ProcessStatus s = processor_.Process(map_, p_map_center_.head<2>());
  last_status_ = s;
  ++stats_.frames_processed;
  stats_.last_observed_cells = s.observed;
  stats_.last_safe_cells = s.safe;
}

namespace {

// a float layer as a colour top view: x up, y left; NaN/unknown black
cv::Mat TopView(const cv::Mat& layer, const cv::Mat& known, double lo, double hi) {
  cv::Mat scaled(layer.size(), CV_8U, cv::Scalar(0));
  for (int r = 0; r < layer.rows; ++r) {
    for (int c = 0; c < layer.cols; ++c) {
      const double v = layer.depth() == CV_8U ? layer.at<std::uint8_t>(r, c) : layer.at<float>(r, c);
      if (!std::isfinite(v) || (!known.empty() && known.at<std::uint8_t>(r, c) == 0)) continue;
      scaled.at<std::uint8_t>(r, c) = static_cast<std::uint8_t>(1 + 254 * std::clamp((v - lo) / (hi - lo), 0.0, 1.0));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_VIRIDIS);
  for (int r = 0; r < scaled.rows; ++r)
    for (int c = 0; c < scaled.cols; ++c)
      if (scaled.at<std::uint8_t>(r, c) == 0) colour.at<cv::Vec3b>(r, c) = {0, 0, 0};
  cv::Mat flipped, big;
  cv::flip(colour, flipped, -1);  // row = x index: flip both so +x is up and +y is left
  cv::resize(flipped, big, cv::Size(), 3, 3, cv::INTER_NEAREST);
  return big;
}

void Write(const std::string& path, const cv::Mat& image) {
  if (!cv::imwrite(path, image)) throw std::runtime_error(path + ": cannot write image");
}

}  // namespace

void WritePerceptionOutputs(const PerceptionPipeline& pipeline, const std::string& dir) {
  const auto& L = pipeline.processor().layers();
  if (!L.elevation.empty()) {
    double lo = 0, hi = 0;
    cv::Mat finite = L.elevation.clone();
    cv::patchNaNs(finite, 0.0);
    cv::minMaxLoc(finite, &lo, &hi, nullptr, nullptr, L.known);
    if (hi - lo < 1e-3) hi = lo + 1e-3;
    Write(dir + "/map_elevation.png", TopView(L.elevation, L.known, lo, hi));
    Write(dir + "/map_normal_z.png", TopView(L.normal_z, L.known, 0.5, 1.0));
    Write(dir + "/map_score.png", TopView(L.score, L.known, 0.0, 1.0));
    Write(dir + "/map_binary_score.png", TopView(L.binary, L.known, 0.0, 1.0));
  }
  // every known cell of the processed submap, for evaluation against the scene's truth
  const std::string csv = dir + "/map.csv";
  std::ofstream out(csv);
  out << "x,y,observed,elevation,normal_z,score,binary\n";
  char buf[160];
  for (int i = 0; i < L.size_x && !L.known.empty(); ++i) {
    for (int j = 0; j < L.size_y; ++j) {
      if (!L.known.at<std::uint8_t>(i, j)) continue;
      const double x = (L.min_index_x + i + 0.5) * L.resolution;
      const double y = (L.min_index_y + j + 0.5) * L.resolution;
      std::snprintf(buf, sizeof(buf), "%.4f,%.4f,%d,%.6f,%.5f,%.4f,%d\n", x, y, L.observed.at<std::uint8_t>(i, j),
                    L.elevation.at<float>(i, j), L.normal_z.at<float>(i, j), L.score.at<float>(i, j),
                    L.binary.at<std::uint8_t>(i, j));
      out << buf;
    }
  }
  if (!out) throw std::runtime_error(csv + ": cannot write");
  // the drift correction's updates
  const std::string drift_csv = dir + "/map_drift.csv";
  std::ofstream d(drift_csv);
  d << "t,offset_m,shift_m,mean_residual_m,feet_used";
  for (const char* leg : {"lf", "rf", "lh", "rh"}) d << ",residual_" << leg << "_m";
  for (const char* leg : {"lf", "rf", "lh", "rh"}) d << ",use_" << leg;
  d << "\n";
  for (const DriftLogRecord& r : pipeline.drift_log()) {
    std::snprintf(buf, sizeof(buf), "%.4f,%.6f,%.6f,%.6f,%d", r.t_s, r.offset_m, r.shift_m, r.mean_residual_m,
                  r.feet_used);
    d << buf;
    for (double v : r.residual_m) {
      std::snprintf(buf, sizeof(buf), ",%.6f", v);
      d << buf;
    }
    for (perception::DriftFoot f : r.foot) d << ',' << static_cast<int>(f);
    d << '\n';
  }
  if (!d) throw std::runtime_error(drift_csv + ": cannot write");
}

}  // namespace stride::app
