#include "foothold/terrain_correction.h"

#include <algorithm>
#include <cmath>

namespace stride::foothold {

const char* ToString(TerrainCorrection correction) {
  switch (correction) {
    case TerrainCorrection::kNone: return "none";
    case TerrainCorrection::kEdgeAvoidance: return "edge_avoidance";
    case TerrainCorrection::kStepOver: return "step_over";
  }
  return "unknown";
}

const char* ToString(EdgeRule rule) {
  switch (rule) {
    case EdgeRule::kPreviousDistance: return "previous_distance";
    case EdgeRule::kDesiredSide: return "desired_side";
  }
  return "unknown";
}

double EdgeGaussianShift(double distance_to_edge_m, const EdgeCorrectionParams& params) {
  const double s2 = params.sigma_m * params.sigma_m;
  return params.peak_shift_m * std::exp(-distance_to_edge_m * distance_to_edge_m / (2.0 * s2));
}

namespace {

// r_hat: previous -> desired, or previous -> edge for a zero-length step; zero if both vanish
Eigen::Vector2d StepDirection(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                              const Eigen::Vector2d& p_plane_edge) {
  Eigen::Vector2d direction = p_plane_desired - p_plane_previous;
  if (direction.norm() < 1e-9) direction = p_plane_edge - p_plane_previous;
  const double norm = direction.norm();
  return norm < 1e-9 ? Eigen::Vector2d::Zero() : Eigen::Vector2d(direction / norm);
}

}  // namespace

CorrectedFoothold StepOverEdge(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                               const Eigen::Vector2d& p_plane_edge, const EdgeCorrectionParams& params) {
  CorrectedFoothold out;
  out.p_plane_corrected = p_plane_desired;
  const Eigen::Vector2d r_hat = StepDirection(p_plane_previous, p_plane_desired, p_plane_edge);
  if (r_hat.isZero()) return out;
  out.p_plane_corrected = p_plane_edge + params.step_over_distance_m * r_hat;  // eq 3.6
  out.correction = TerrainCorrection::kStepOver;
  out.shift_m = (out.p_plane_corrected - p_plane_desired).norm();
  return out;
}

CorrectedFoothold PushBackFromEdge(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                                   const Eigen::Vector2d& p_plane_edge, const EdgeCorrectionParams& params) {
  CorrectedFoothold out;
  out.p_plane_corrected = p_plane_desired;
  const Eigen::Vector2d r_hat = StepDirection(p_plane_previous, p_plane_desired, p_plane_edge);
  if (r_hat.isZero()) return out;
  const double f = EdgeGaussianShift((p_plane_desired - p_plane_edge).norm(), params);  // eq 3.4
  out.p_plane_corrected = p_plane_desired - f * r_hat;                                  // eq 3.5
  out.correction = TerrainCorrection::kEdgeAvoidance;
  out.shift_m = f;
  return out;
}

CorrectedFoothold HoldBeforeEdge(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                                 const Eigen::Vector2d& p_plane_unsafe_entry, double margin_m) {
  CorrectedFoothold out;
  out.p_plane_corrected = p_plane_desired;
  const Eigen::Vector2d r_hat = StepDirection(p_plane_previous, p_plane_desired, p_plane_unsafe_entry);
  if (r_hat.isZero()) return out;
  const double step = std::max(0.0, (p_plane_desired - p_plane_previous).dot(r_hat));
  const double along = std::clamp((p_plane_unsafe_entry - p_plane_previous).dot(r_hat) - margin_m, 0.0, step);
  out.p_plane_corrected = p_plane_previous + along * r_hat;
  out.correction = TerrainCorrection::kEdgeAvoidance;
  out.shift_m = (out.p_plane_corrected - p_plane_desired).norm();
  return out;
}

CorrectedFoothold CorrectFootholdForEdge(const Eigen::Vector2d& p_plane_previous,
                                         const Eigen::Vector2d& p_plane_desired, bool edge_found,
                                         const Eigen::Vector2d& p_plane_edge, double previous_to_edge_m,
                                         const EdgeCorrectionParams& params, double step_over_bias_m) {
  if (!edge_found) {
    CorrectedFoothold out;
    out.p_plane_corrected = p_plane_desired;
    return out;
  }
  const Eigen::Vector2d r_hat = StepDirection(p_plane_previous, p_plane_desired, p_plane_edge);
  const bool step_over = params.rule == EdgeRule::kDesiredSide
                             ? (p_plane_desired - p_plane_edge).dot(r_hat) > -step_over_bias_m
                             : previous_to_edge_m < params.critical_distance_m + step_over_bias_m;
  return step_over ? StepOverEdge(p_plane_previous, p_plane_desired, p_plane_edge, params)
                   : PushBackFromEdge(p_plane_previous, p_plane_desired, p_plane_edge, params);
}

}  // namespace stride::foothold
