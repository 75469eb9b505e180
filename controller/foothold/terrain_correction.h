// Foothold correction with terrain knowledge (thesis Sec 3.3, eq 3.4-3.6), in plane xy [m].
// Real-time safe: no allocation, no throw.
#pragma once

#include <Eigen/Core>

namespace stride::foothold {

enum class TerrainCorrection : int {
  kNone = 0,           // no unsafe cell between the previous and the desired foothold
  kEdgeAvoidance = 1,  // eq 3.4-3.5: Gaussian shift back along r_hat
  kStepOver = 2,       // eq 3.6: previous foothold within d_crit of the edge
};
const char* ToString(TerrainCorrection correction);

// How Sec 3.3.3 chooses between the push-back (eq 3.5) and the step-over (eq 3.6).
enum class EdgeRule : int {
  // the thesis: step over when the previous foothold lies within d_crit of the edge
  kPreviousDistance = 0,
  // step over when the desired foothold lies past the edge (along r_hat), else push back
  // (not in the thesis; with edge_peak_shift_m = w the corrected foothold is the nearer of
  // the two to the desired one). Every leg then keeps to its hip: on stairs a front foot no longer steps over
  // each edge as soon as it stands near one (running a tread ahead of its hip) while a
  // hind foot, farther than d_crit from its first edge, is pushed back (a tread behind)
  kDesiredSide = 1,
};
const char* ToString(EdgeRule rule);

struct EdgeCorrectionParams {
  EdgeRule rule = EdgeRule::kPreviousDistance;
  double sigma_m = 0.05;               // sigma of eq 3.4 [m] > 0
  double peak_shift_m = 0.08;          // w / sqrt(2 pi sigma^2) of eq 3.4 [m]
  double critical_distance_m = 0.12;   // d_crit [m]
  double step_over_distance_m = 0.12;  // w of eq 3.6 [m]
};

// eq 3.4, f = w / sqrt(2 pi sigma^2) exp(-d^2 / (2 sigma^2)) with the normalisation folded
// into peak_shift_m: f(d) = peak_shift_m exp(-d^2 / (2 sigma^2)) [m], d = |P_r_Des - P_r_Edge|.
double EdgeGaussianShift(double distance_to_edge_m, const EdgeCorrectionParams& params);

struct CorrectedFoothold {
  Eigen::Vector2d p_plane_corrected = Eigen::Vector2d::Zero();  // P_r_Corr [m]
  TerrainCorrection correction = TerrainCorrection::kNone;
  double shift_m = 0.0;  // f of eq 3.4 (avoidance) or |corrected - desired| (step over)
};

// The candidates of Sec 3.3.3 for a found edge, r_hat as below:
//   StepOverEdge    eq 3.6, P_r_Corr = P_r_Edge + w r_hat
//   PushBackFromEdge eq 3.5, P_r_Corr = P_r_Des - f r_hat
//   HoldBeforeEdge  the foothold kept short of the edge (not in the thesis): the point
//                   margin_m before the unsafe entry (where the segment enters the
//                   edge's band) along r_hat, moved onto the segment previous -> desired
//                   (no step backwards, no step past the desired one); correction
//                   kEdgeAvoidance. Used instead of a step-over that would
//                   raise or lower a leg too far from the other pair (FootholdConfig::
//                   max_pair_rise_m): unlike eq 3.5 it never lands in the edge's band
//                   when the desired foothold lies far beyond the edge.
CorrectedFoothold StepOverEdge(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                               const Eigen::Vector2d& p_plane_edge, const EdgeCorrectionParams& params);
CorrectedFoothold PushBackFromEdge(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                                   const Eigen::Vector2d& p_plane_edge, const EdgeCorrectionParams& params);
CorrectedFoothold HoldBeforeEdge(const Eigen::Vector2d& p_plane_previous, const Eigen::Vector2d& p_plane_desired,
                                 const Eigen::Vector2d& p_plane_unsafe_entry, double margin_m);

// Applies eq 3.5 or eq 3.6 to the desired foothold.
//   p_plane_previous   P_r_Prev, the previous foothold of the leg (stance or lift-off
//                      position): start of the unsafe search and of r_hat [m]
//   p_plane_desired    P_r_Des of eq 3.3 [m]
//   edge_found         the search found unsafe terrain between the two
//   p_plane_edge       P_r_Edge [m]
//   previous_to_edge_m distance from the previous foothold to the edge [m]
//   step_over_bias_m   shifts the rule's threshold towards the step-over (> 0) or the
//                      push-back (< 0) [m]: the hysteresis of a choice made before for
//                      the same step (not in the thesis; 0: the rule as stated)
// r_hat = (P_r_Des - P_r_Prev) / |.| (falls back to the direction towards the edge when
// the two coincide). Step over (eq 3.6, P_r_Corr = P_r_Edge + w r_hat) when the rule says
// so: kPreviousDistance, previous_to_edge_m < d_crit + bias; kDesiredSide,
// (P_r_Des - P_r_Edge) . r_hat > -bias. Else eq 3.5, P_r_Corr = P_r_Des - f r_hat.
CorrectedFoothold CorrectFootholdForEdge(const Eigen::Vector2d& p_plane_previous,
                                         const Eigen::Vector2d& p_plane_desired, bool edge_found,
                                         const Eigen::Vector2d& p_plane_edge, double previous_to_edge_m,
                                         const EdgeCorrectionParams& params, double step_over_bias_m = 0.0);

}  // namespace stride::foothold
