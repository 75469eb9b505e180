#include "foothold/terrain_correction.h"

#include <cmath>

namespace stride::foothold {

const char* ToString(TerrainCorrection correction) {
  switch (correction) {
    case TerrainCorrection::kNone:
      return "none";
    case TerrainCorrection::kEdgeAvoidance:
      return "edge_avoidance";
    case TerrainCorrection::kStepOver:
      return "step_over";
  }
  return "unknown";
}

double EdgeGaussianShift(double distance_to_edge_m, const EdgeCorrectionParams& params) {
  const double s2 = params.sigma_m * params.sigma_m;
  return params.peak_shift_m * std::exp(-distance_to_edge_m * distance_to_edge_m / (2.0 * s2));
}

CorrectedFoothold CorrectFootholdForEdge(const Eigen::Vector2d& p_plane_previous,
                                         const Eigen::Vector2d& p_plane_desired, bool edge_found,
                                         const Eigen::Vector2d& p_plane_edge,
                                         double previous_to_edge_m,
                                         const EdgeCorrectionParams& params) {
  CorrectedFoothold out;
  out.p_plane_corrected = p_plane_desired;
  if (!edge_found) return out;

  // r_hat: previous -> desired, or previous -> edge for a zero-length step
  Eigen::Vector2d direction = p_plane_desired - p_plane_previous;
  if (direction.norm() < 1e-9) direction = p_plane_edge - p_plane_previous;
  const double norm = direction.norm();
  if (norm < 1e-9) return out;
  const Eigen::Vector2d r_hat = direction / norm;

  if (previous_to_edge_m < params.critical_distance_m) {
    // eq 3.6: land a safe distance beyond the edge
    out.p_plane_corrected = p_plane_edge + params.step_over_distance_m * r_hat;
    out.correction = TerrainCorrection::kStepOver;
    out.shift_m = (out.p_plane_corrected - p_plane_desired).norm();
    return out;
  }
  // eq 3.4-3.5: continuous Gaussian push back along r_hat
  const double f = EdgeGaussianShift((p_plane_desired - p_plane_edge).norm(), params);
  out.p_plane_corrected = p_plane_desired - f * r_hat;
  out.correction = TerrainCorrection::kEdgeAvoidance;
  out.shift_m = f;
  return out;
}

}  // namespace stride::foothold
