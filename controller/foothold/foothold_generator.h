// Foothold generator (thesis ch. 3): virtual plane (Sec 3.1) -> LIP footholds (eq 3.1-3.3)
// -> terrain correction (eq 3.4-3.6, through a TerrainQuery) -> foothold QP (eq 3.7-3.9)
// with a kinematic polygon around each projected hip, solved by qp::DenseQpSolver.
//
// QP (xi in R^8, (x, y) of each leg's foothold in the plane, legs LF, RF, LH, RH):
//   min sum_i 1/2 (xi_i - r_Corr_i)' W_Corr (xi_i - r_Corr_i)
//           + 1/2 (xi_i - r_Prev_i)' W_Prev (xi_i - r_Prev_i)       (eq 3.7-3.9)
//   s.t. n_k' (xi_i - c_i) <= rho_i cos(pi / N),  k = 0..N-1           (polygon, D xi <= f)
// with c_i the hip projected along gravity onto the plane, rho_i the polygon radius of
// FootholdConfig, n_k = (cos theta_k, sin theta_k), theta_k = (2k + 1) pi / N. r_Prev_i is
// the previous QP solution of the leg (re-expressed in the current plane); without one
// (first call, after Reset/ResetLeg) it is r_Corr_i, so the term vanishes. The Hessian is
// constant and factorised once in Configure().
//
// Lifecycle: Configure (allocates, throws std::invalid_argument) -> Reset -> Compute
// (never allocates, never throws; returns a status). Not thread-safe: one instance per
// planner thread.
#pragma once

#include <Eigen/Core>
#include <array>

#include "foothold/foothold_config.h"
#include "foothold/terrain_correction.h"
#include "foothold/terrain_query.h"
#include "foothold/virtual_plane.h"
#include "hal/robot_types.h"
#include "qp/dense_qp.h"

namespace stride::foothold {

inline constexpr int kNumLegs = hal::kNumLegs;  // LF, RF, LH, RH (gait::Leg order)

// What the planner must fill before each Compute (world frame, SI).
struct FootholdInput {
  // previous foothold of each leg: the stance position, or the lift-off position of a leg
  // in swing. Plane fit (Sec 3.1), start of the unsafe search and of r_hat (Sec 3.3) [m]
  std::array<Eigen::Vector3d, kNumLegs> p_world_foot_previous{};
  // hip (HFE joint centre) positions at the time the footholds are planned for [m]
  std::array<Eigen::Vector3d, kNumLegs> p_world_hip{};
  Eigen::Vector3d p_world_base = Eigen::Vector3d::Zero();              // base origin [m]
  Eigen::Vector3d v_world_base = Eigen::Vector3d::Zero();              // measured [m/s]
  Eigen::Vector3d v_world_base_desired = Eigen::Vector3d::Zero();      // reference [m/s]
  Eigen::Vector3d omega_world_base_desired = Eigen::Vector3d::Zero();  // reference [rad/s]
  // stance duration of each leg's coming stance phase (w_FF = fraction * this) [s]
  std::array<double, kNumLegs> stance_duration_s{};
  // the leg is in swing now: a push-back-or-step-over choice the pair rise rules made in a
  // swing is kept until it ends (a hold turning into a step-over mid-swing retargets the
  // foot by a tread)
  std::array<bool, kNumLegs> in_swing{};
  // swing phase in [0, 1] (0 in stance): from FootholdConfig::step_over_latch_phase on, a
  // swing keeps Sec 3.3.3's choice of its last planner cycle [-]
  std::array<double, kNumLegs> swing_phase{};
};

// Why the edge correction differs from Sec 3.3.3's choice (not in the thesis).
enum class EdgeSwitch : int {
  kNone = 0,
  kReachCheck = 1,    // edge_reach_check: the other correction is closer to reach
  kPairRiseHold = 2,  // a step-over above max_pair_rise_m, held before the edge
  kCatchUp = 3,       // a push-back above catch_up_pair_rise_m, stepping over
  kSwingLatch = 4,    // a pair rise rule's choice made earlier in this swing kept
};
inline constexpr int kNumEdgeSwitches = 5;
const char* ToString(EdgeSwitch edge_switch);

struct LegFoothold {
  Eigen::Vector2d p_plane_hip = Eigen::Vector2d::Zero();          // c_i, projected hip
  Eigen::Vector2d p_plane_default = Eigen::Vector2d::Zero();      // P_r_Def
  Eigen::Vector2d p_plane_feedforward = Eigen::Vector2d::Zero();  // P_r_DesFF, eq 3.1
  Eigen::Vector2d feedback_shift = Eigen::Vector2d::Zero();       // P_r_DesFB, eq 3.2
  Eigen::Vector2d p_plane_desired = Eigen::Vector2d::Zero();      // P_r_Des, eq 3.3
  Eigen::Vector2d p_plane_corrected = Eigen::Vector2d::Zero();    // P_r_Corr, eq 3.5/eq 3.6
  Eigen::Vector2d p_plane_foothold = Eigen::Vector2d::Zero();     // QP solution
  // the QP foothold on the virtual plane; the planner replaces z by the terrain height
  // when a height map is available [m]
  Eigen::Vector3d p_world_foothold = Eigen::Vector3d::Zero();
  double hip_height_m = 0.0;      // h_i along gravity [m]
  double polygon_radius_m = 0.0;  // rho_i [m]
  TerrainCorrection correction = TerrainCorrection::kNone;
  UnsafeCellQuery edge;                        // raw query result (world xy)
  bool kinematic_limit_active = false;         // a polygon edge is active at the solution
  EdgeSwitch edge_switch = EdgeSwitch::kNone;  // the last rule that changed the correction
  // largest terrain height difference to the other pair's previous footholds (edge found) [m]
  double pair_rise_m = 0.0;
  // a step-over target moved this far on along r_hat to safe terrain [m]
  double step_over_advance_m = 0.0;
};

enum class FootholdStatus {
  kOk,
  kNotConfigured,
  kInvalidInput,  // non-finite input: outputs untouched
  kQpFallback,    // the QP did not return optimal: footholds are the corrected targets
                  // pulled radially into their polygons (feasible, not optimal)
};
const char* ToString(FootholdStatus status);

struct FootholdOutput {
  VirtualPlane plane;
  std::array<LegFoothold, kNumLegs> legs{};
  FootholdStatus status = FootholdStatus::kNotConfigured;
  qp::QpStatus qp_status = qp::QpStatus::kInvalidInput;
  int qp_iterations = 0;
};

// Regular polygon of the QP (see top): false if p_plane lies outside by more than tol.
bool InsideKinematicPolygon(const Eigen::Vector2d& p_plane, const Eigen::Vector2d& center, double radius_m,
                            int num_edges, double tolerance_m = 1e-9);

class FootholdGenerator {
 public:
  // Validates the config, sizes and factorises the QP. Throws std::invalid_argument.
  void Configure(const FootholdConfig& config);
  // Forgets the previous solutions of eq 3.9 (all legs / one leg). Call ResetLeg at
  // lift-off so a new step is not pulled back towards the last one.
  void Reset();
  void ResetLeg(int leg);

  // One foothold computation for all four legs. `terrain` may be null (or the config's
  // terrain_correction false): the LIP footholds go to the QP uncorrected.
  FootholdStatus Compute(const FootholdInput& input, const TerrainQuery* terrain, FootholdOutput* output);

  const FootholdConfig& config() const { return config_; }
  bool configured() const { return configured_; }

 private:
  double PolygonRadius(double hip_height_m) const;
  // Smallest margin [m] of the HFE-to-foothold distance to [min_leg_length_m,
  // max_leg_length_m] while the hip moves from input.p_world_hip[leg] on at the desired
  // velocity for the leg's stance duration, its height above the virtual plane kept
  // (negative: out of reach). The foothold's height is the terrain's where known, else
  // the plane's.
  double ReachMargin(int leg, const Eigen::Vector2d& p_plane_foothold, double hip_height_m, const FootholdInput& input,
                     const VirtualPlane& plane, const TerrainQuery& terrain) const;

  // The correction of Sec 3.3.3 for leg i with a found edge, and the rules after it (reach
  // check, pair rise, safe landing, reachability, swing latch); fills leg.edge_switch,
  // pair_rise_m and step_over_advance_m.
  CorrectedFoothold CorrectForEdge(int i, const Eigen::Vector2d& p_plane_prev, const Eigen::Vector2d& p_plane_edge,
                                   const FootholdInput& input, const VirtualPlane& plane, const TerrainQuery& terrain,
                                   LegFoothold* leg);
  // Largest |terrain height at the foothold - terrain height at a previous foothold of
  // the other pair| [m]; heights from the terrain where known, else the plane / the
  // previous foothold's z.
  double PairRise(int leg, const Eigen::Vector2d& p_plane_foothold, const FootholdInput& input,
                  const VirtualPlane& plane, const TerrainQuery& terrain) const;

  FootholdConfig config_;
  EdgeCorrectionParams edge_params_;
  bool configured_ = false;
  qp::DenseQpSolver qp_;
  Eigen::VectorXd g_, b_in_, x_;
  Eigen::MatrixXd A_in_, A_eq_;
  Eigen::VectorXd b_eq_;
  Eigen::MatrixXd normals_;  // N x 2, outward edge normals n_k
  std::array<Eigen::Vector3d, kNumLegs> p_world_previous_solution_{};
  std::array<bool, kNumLegs> has_previous_solution_{};
  // the pair rise rules' choice kept for the rest of a swing: -1 none, 0 hold, 1 step-over
  std::array<int, kNumLegs> swing_choice_{-1, -1, -1, -1};
  // Sec 3.3.3's last choice for the step from rule_choice_previous_ (the previous foothold
  // it was made for), the side of step_over_hysteresis_m: -1 none, 0 push-back, 1 step-over
  std::array<int, kNumLegs> rule_choice_{-1, -1, -1, -1};
  std::array<Eigen::Vector2d, kNumLegs> rule_choice_previous_{};
};

}  // namespace stride::foothold
