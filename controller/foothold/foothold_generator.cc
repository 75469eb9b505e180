#include "foothold/foothold_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "foothold/lip_foothold.h"
#include "foothold/terrain_placement.h"

namespace stride::foothold {
namespace {

// mirror signs (x: front +, hind -; y: left +, right -) in LF, RF, LH, RH order
constexpr std::array<double, kNumLegs> kSignX = {1.0, 1.0, -1.0, -1.0};
constexpr std::array<double, kNumLegs> kSignY = {1.0, -1.0, 1.0, -1.0};

double EdgeAngle(int k, int num_edges) { return (2.0 * k + 1.0) * std::numbers::pi / num_edges; }

bool AllFinite(const FootholdInput& in) {
  bool ok = in.p_world_base.allFinite() && in.v_world_base.allFinite() && in.v_world_base_desired.allFinite() &&
            in.omega_world_base_desired.allFinite();
  for (int i = 0; i < kNumLegs; ++i) {
    ok = ok && in.p_world_foot_previous[i].allFinite() && in.p_world_hip[i].allFinite() &&
         std::isfinite(in.stance_duration_s[i]) && in.stance_duration_s[i] >= 0.0;
  }
  return ok;
}

// c + s (p - c) with the largest s in [0, 1] that keeps the point in the polygon
Eigen::Vector2d PullIntoPolygon(const Eigen::Vector2d& p, const Eigen::Vector2d& center, double radius_m,
                                int num_edges) {
  const double apothem = radius_m * std::cos(std::numbers::pi / num_edges);
  const Eigen::Vector2d d = p - center;
  double scale = 1.0;
  for (int k = 0; k < num_edges; ++k) {
    const double t = EdgeAngle(k, num_edges);
    const double along = std::cos(t) * d.x() + std::sin(t) * d.y();
    if (along > apothem) scale = std::min(scale, apothem / along);
  }
  return center + scale * d;
}

}  // namespace

const char* ToString(EdgeSwitch edge_switch) {
  switch (edge_switch) {
    case EdgeSwitch::kNone: return "none";
    case EdgeSwitch::kReachCheck: return "reach_check";
    case EdgeSwitch::kPairRiseHold: return "pair_rise_hold";
    case EdgeSwitch::kCatchUp: return "catch_up";
    case EdgeSwitch::kSwingLatch: return "swing_latch";
  }
  return "unknown";
}

const char* ToString(FootholdStatus status) {
  switch (status) {
    case FootholdStatus::kOk: return "ok";
    case FootholdStatus::kNotConfigured: return "not_configured";
    case FootholdStatus::kInvalidInput: return "invalid_input";
    case FootholdStatus::kQpFallback: return "qp_fallback";
  }
  return "unknown";
}

bool InsideKinematicPolygon(const Eigen::Vector2d& p_plane, const Eigen::Vector2d& center, double radius_m,
                            int num_edges, double tolerance_m) {
  const double apothem = radius_m * std::cos(std::numbers::pi / num_edges);
  const Eigen::Vector2d d = p_plane - center;
  for (int k = 0; k < num_edges; ++k) {
    const double t = EdgeAngle(k, num_edges);
    if (std::cos(t) * d.x() + std::sin(t) * d.y() > apothem + tolerance_m) return false;
  }
  return true;
}

void FootholdGenerator::Configure(const FootholdConfig& config) {
  Validate(config);
  config_ = config;
  edge_params_.rule = config.edge_rule;
  edge_params_.sigma_m = config.edge_sigma_m;
  edge_params_.peak_shift_m = config.edge_peak_shift_m;
  edge_params_.critical_distance_m = config.step_over_critical_distance_m;
  edge_params_.step_over_distance_m = config.step_over_distance_m;

  const int n = 2 * kNumLegs;
  const int num_edges = config.polygon_num_edges;
  const int m = kNumLegs * num_edges;
  qp_.Configure(n, 0, m);

  // constant Hessian: blockdiag(W_Corr + W_Prev)
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < kNumLegs; ++i) {
    H(2 * i, 2 * i) = config.corrected_weight.x() + config.previous_weight.x();
    H(2 * i + 1, 2 * i + 1) = config.corrected_weight.y() + config.previous_weight.y();
  }
  if (!qp_.FactorizeHessian(H)) {
    throw std::invalid_argument("foothold: QP Hessian W_Corr + W_Prev is not positive definite");
  }

  // constant rows: -n_k' xi_i >= -(apothem + n_k' c_i); only b_in changes per call
  normals_.resize(num_edges, 2);
  for (int k = 0; k < num_edges; ++k) {
    normals_(k, 0) = std::cos(EdgeAngle(k, num_edges));
    normals_(k, 1) = std::sin(EdgeAngle(k, num_edges));
  }
  A_in_ = Eigen::MatrixXd::Zero(m, n);
  for (int i = 0; i < kNumLegs; ++i) {
    for (int k = 0; k < num_edges; ++k) {
      A_in_(i * num_edges + k, 2 * i) = -normals_(k, 0);
      A_in_(i * num_edges + k, 2 * i + 1) = -normals_(k, 1);
    }
  }
  b_in_ = Eigen::VectorXd::Zero(m);
  g_ = Eigen::VectorXd::Zero(n);
  x_ = Eigen::VectorXd::Zero(n);
  A_eq_.resize(0, n);
  b_eq_.resize(0);
  configured_ = true;
  Reset();
}

void FootholdGenerator::Reset() {
  for (int i = 0; i < kNumLegs; ++i) ResetLeg(i);
}

void FootholdGenerator::ResetLeg(int leg) {
  if (leg < 0 || leg >= kNumLegs) return;
  has_previous_solution_[leg] = false;
  swing_choice_[leg] = -1;
  rule_choice_[leg] = -1;
}

double FootholdGenerator::PolygonRadius(double hip_height_m) const {
  const double l = config_.max_leg_length_m;
  const double h = std::max(hip_height_m, 0.0);
  const double reach = h < l ? std::sqrt(l * l - h * h) : 0.0;
  return std::clamp(reach, config_.min_polygon_radius_m, config_.max_polygon_radius_m);
}

double FootholdGenerator::ReachMargin(int leg, const Eigen::Vector2d& p_plane_foothold, double hip_height_m,
                                      const FootholdInput& in, const VirtualPlane& plane,
                                      const TerrainQuery& terrain) const {
  Eigen::Vector3d foot = plane.PlanePointToWorld(p_plane_foothold);
  const TerrainSample sample = terrain.Sample(foot.head<2>());
  if (sample.known) foot.z() = sample.height_m;
  // the hip path, a straight segment a -> b, at its height above the plane
  const Eigen::Vector2d a_xy = in.p_world_hip[leg].head<2>();
  const Eigen::Vector2d b_xy = a_xy + in.v_world_base_desired.head<2>() * in.stance_duration_s[leg];
  const Eigen::Vector3d a(a_xy.x(), a_xy.y(), plane.HeightAt(a_xy.x(), a_xy.y()) + hip_height_m);
  const Eigen::Vector3d b(b_xy.x(), b_xy.y(), plane.HeightAt(b_xy.x(), b_xy.y()) + hip_height_m);
  const Eigen::Vector3d ab = b - a;
  const double s = ab.squaredNorm() > 1e-12 ? std::clamp((foot - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
  const double closest = (a + s * ab - foot).norm();
  const double farthest = std::max((a - foot).norm(), (b - foot).norm());  // |.| is convex along the segment
  return std::min(closest - config_.min_leg_length_m, config_.max_leg_length_m - farthest);
}

CorrectedFoothold FootholdGenerator::CorrectForEdge(int i, const Eigen::Vector2d& p_plane_prev,
                                                    const Eigen::Vector2d& p_plane_edge, const FootholdInput& in,
                                                    const VirtualPlane& plane, const TerrainQuery& terrain,
                                                    LegFoothold* leg) {
  const Eigen::Vector2d& desired = leg->p_plane_desired;
  // Sec 3.3.3 with hysteresis: the choice made before for a step from the same previous
  // foothold is kept unless the distance moves step_over_hysteresis_m past the threshold
  const Eigen::Vector2d previous_xy = in.p_world_foot_previous[i].head<2>();
  constexpr double kSameFoothold_m = 0.02;
  if (rule_choice_[i] >= 0 && (previous_xy - rule_choice_previous_[i]).norm() > kSameFoothold_m) rule_choice_[i] = -1;
  const double bias = rule_choice_[i] < 0 ? 0.0 : (rule_choice_[i] == 1 ? 1.0 : -1.0) * config_.step_over_hysteresis_m;
  CorrectedFoothold c = CorrectFootholdForEdge(p_plane_prev, desired, true, p_plane_edge, leg->edge.distance_to_edge_m,
                                               edge_params_, bias);
  auto stepping_over = [&] { return c.correction == TerrainCorrection::kStepOver; };
  // late in a swing the choice of the last cycle stands (the foot is on its way)
  const bool late_swing = in.in_swing[i] && in.swing_phase[i] >= config_.step_over_latch_phase;
  if (late_swing && rule_choice_[i] >= 0 && rule_choice_[i] != (stepping_over() ? 1 : 0)) {
    c = rule_choice_[i] == 1 ? StepOverEdge(p_plane_prev, desired, p_plane_edge, edge_params_)
                             : PushBackFromEdge(p_plane_prev, desired, p_plane_edge, edge_params_);
    leg->edge_switch = EdgeSwitch::kSwingLatch;
  }
  if (c.correction != TerrainCorrection::kNone) {
    rule_choice_[i] = stepping_over() ? 1 : 0;
    rule_choice_previous_[i] = previous_xy;
  }
  const Eigen::Vector2d p_plane_entry = plane.WorldXyToPlane(leg->edge.p_world_unsafe_entry);
  const double hold_margin = config_.hold_margin_m;
  // the other correction: step-over <-> push-back (or the hold, which never lands in the band)
  auto other = [&](bool hold) {
    if (stepping_over()) {
      return hold ? HoldBeforeEdge(p_plane_prev, desired, p_plane_entry, hold_margin)
                  : PushBackFromEdge(p_plane_prev, desired, p_plane_edge, edge_params_);
    }
    return StepOverEdge(p_plane_prev, desired, p_plane_edge, edge_params_);
  };
  auto world_xy = [&](const Eigen::Vector2d& p_plane) -> Eigen::Vector2d {
    return plane.PlanePointToWorld(p_plane).head<2>();
  };

  if (config_.edge_reach_check) {
    const CorrectedFoothold alternative = other(false);
    const double margin = ReachMargin(i, c.p_plane_corrected, leg->hip_height_m, in, plane, terrain);
    if (margin < 0.0 && ReachMargin(i, alternative.p_plane_corrected, leg->hip_height_m, in, plane, terrain) > margin) {
      c = alternative;
      leg->edge_switch = EdgeSwitch::kReachCheck;
    }
  }
  // pair rise: hold a leading leg, let a trailing one catch up
  leg->pair_rise_m = PairRise(i, c.p_plane_corrected, in, plane, terrain);
  const double limit = stepping_over() ? config_.max_pair_rise_m : config_.catch_up_pair_rise_m;
  if (limit > 0.0 && leg->pair_rise_m > limit) {
    const CorrectedFoothold alternative = other(true);
    const double rise = PairRise(i, alternative.p_plane_corrected, in, plane, terrain);
    // a catch-up step-over must lie within the kinematic polygon (the QP would pull it
    // back onto the edge)
    const bool reachable =
        stepping_over() || InsideKinematicPolygon(alternative.p_plane_corrected, leg->p_plane_hip,
                                                  PolygonRadius(leg->hip_height_m), config_.polygon_num_edges, 0.0);
    if (rise < leg->pair_rise_m && reachable) {
      leg->edge_switch = stepping_over() ? EdgeSwitch::kPairRiseHold : EdgeSwitch::kCatchUp;
      c = alternative;
      leg->pair_rise_m = rise;
    }
  }
  // a swing keeps a choice the pair rise rules made (the rise changes as the other pair
  // steps; on rubble and single steps the map's updates may change Sec 3.3.3's choice freely)
  if (in.in_swing[i]) {
    const int choice = stepping_over() ? 1 : 0;
    const bool pair_rule = leg->edge_switch == EdgeSwitch::kPairRiseHold || leg->edge_switch == EdgeSwitch::kCatchUp;
    if (swing_choice_[i] < 0) {
      if (pair_rule) swing_choice_[i] = choice;
    } else if (swing_choice_[i] != choice) {
      c = swing_choice_[i] == 1 ? StepOverEdge(p_plane_prev, desired, p_plane_edge, edge_params_)
                                : HoldBeforeEdge(p_plane_prev, desired, p_plane_entry, hold_margin);
      leg->edge_switch = EdgeSwitch::kSwingLatch;
    }
  }
  // a step-over lands on safe terrain: on along r_hat past the rest of the band (at most
  // another 2 w)
  if (stepping_over() && config_.step_over_safe_landing) {
    const Eigen::Vector2d r_hat = (c.p_plane_corrected - p_plane_edge).normalized();
    constexpr double kStep = 0.02;  // [m] about the map resolution
    const int steps = static_cast<int>(std::ceil(2.0 * config_.step_over_distance_m / kStep));
    for (int k = 0; k <= steps && r_hat.allFinite(); ++k) {
      const Eigen::Vector2d p = c.p_plane_corrected + k * kStep * r_hat;
      if (SafeWithClearance(terrain, world_xy(p), config_.placement_clearance_m)) {
        leg->step_over_advance_m = k * kStep;
        c.p_plane_corrected = p;
        break;
      }
    }
  }
  return c;
}

double FootholdGenerator::PairRise(int leg, const Eigen::Vector2d& p_plane_foothold, const FootholdInput& in,
                                   const VirtualPlane& plane, const TerrainQuery& terrain) const {
  const Eigen::Vector3d foot = plane.PlanePointToWorld(p_plane_foothold);
  const TerrainSample here = terrain.Sample(foot.head<2>());
  const double height = here.known ? here.height_m : foot.z();
  double rise = 0.0;
  for (int j = 0; j < kNumLegs; ++j) {
    if (kSignX[j] == kSignX[leg]) continue;  // the same pair
    const Eigen::Vector3d& other = in.p_world_foot_previous[j];
    const TerrainSample there = terrain.Sample(other.head<2>());
    rise = std::max(rise, std::abs(height - (there.known ? there.height_m : other.z())));
  }
  return rise;
}

FootholdStatus FootholdGenerator::Compute(const FootholdInput& in, const TerrainQuery* terrain, FootholdOutput* out) {
  if (!configured_) {
    out->status = FootholdStatus::kNotConfigured;
    return out->status;
  }
  if (!AllFinite(in)) {
    out->status = FootholdStatus::kInvalidInput;
    return out->status;
  }
  const int num_edges = config_.polygon_num_edges;

  // Sec 3.1: virtual plane through the previous footholds, x along the footprint heading
  const std::span<const Eigen::Vector3d, kNumLegs> feet(in.p_world_foot_previous);
  out->plane = FitVirtualPlane(feet, FootprintHeading(feet), config_.plane_collinear_tolerance_m2);
  const VirtualPlane& plane = out->plane;

  // torso reference and measurement in the plane
  const Eigen::Vector2d p_plane_base = plane.ProjectAlongGravity(in.p_world_base);
  const Eigen::Vector2d v_plane_base = plane.VectorToPlane(in.v_world_base).head<2>();
  const Eigen::Vector2d v_plane_desired = plane.VectorToPlane(in.v_world_base_desired).head<2>();
  const double omega_desired_z = plane.normal_world().dot(in.omega_world_base_desired);

  const Eigen::Vector2d w_corr = config_.corrected_weight;
  const Eigen::Vector2d w_prev = config_.previous_weight;
  for (int i = 0; i < kNumLegs; ++i) {
    LegFoothold& leg = out->legs[i];
    const Eigen::Vector3d& hip = in.p_world_hip[i];

    // Sec 3.2.1: default foothold under the hip (telescopic strut) plus the mirrored offset
    leg.p_plane_hip = plane.ProjectAlongGravity(hip);
    leg.hip_height_m = hip.z() - plane.HeightAt(hip.x(), hip.y());
    leg.p_plane_default = leg.p_plane_hip + Eigen::Vector2d(kSignX[i] * config_.default_offset_lf_m.x(),
                                                            kSignY[i] * config_.default_offset_lf_m.y());
    // eq 3.1-3.3; turning lever: base to the default foothold
    const double w_ff = config_.feedforward_stance_fraction * in.stance_duration_s[i];
    leg.p_plane_feedforward = FeedforwardFoothold(leg.p_plane_default, w_ff, v_plane_desired, omega_desired_z,
                                                  leg.p_plane_default - p_plane_base);
    leg.feedback_shift =
        FeedbackShift(config_.feedback_gain, leg.hip_height_m, config_.gravity_mps2, v_plane_base, v_plane_desired);
    leg.p_plane_desired = DesiredFoothold(leg.p_plane_feedforward, leg.feedback_shift);

    // Sec 3.3: closest unsafe terrain between the previous and the desired foothold
    leg.edge = UnsafeCellQuery{};
    leg.correction = TerrainCorrection::kNone;
    leg.edge_switch = EdgeSwitch::kNone;
    leg.pair_rise_m = leg.step_over_advance_m = 0.0;
    if (!in.in_swing[i]) swing_choice_[i] = -1;
    leg.p_plane_corrected = leg.p_plane_desired;
    if (config_.terrain_correction && terrain != nullptr) {
      const Eigen::Vector3d& prev = in.p_world_foot_previous[i];
      Eigen::Vector2d p_world_end = plane.PlanePointToWorld(leg.p_plane_desired).head<2>();
      // the lookahead only for a step along the commanded travel (foothold_config.h)
      const Eigen::Vector2d step = p_world_end - prev.head<2>();
      if (step.norm() > 1e-9 && step.dot(in.v_world_base_desired.head<2>()) >= 0.0) {
        p_world_end += config_.edge_lookahead_m * step.normalized();
      }
      leg.edge = terrain->ClosestUnsafe(prev.head<2>(), p_world_end);
      if (leg.edge.found && leg.edge.p_world_edge.allFinite() && std::isfinite(leg.edge.distance_to_edge_m)) {
        const Eigen::Vector2d p_plane_prev = plane.ProjectAlongGravity(prev);
        const Eigen::Vector2d p_plane_edge = plane.WorldXyToPlane(leg.edge.p_world_edge);
        const CorrectedFoothold c = CorrectForEdge(i, p_plane_prev, p_plane_edge, in, plane, *terrain, &leg);
        leg.p_plane_corrected = c.p_plane_corrected;
        leg.correction = c.correction;
      }
    }

    // eq 3.8-3.9: gradient; polygon right-hand sides
    const Eigen::Vector2d r_prev =
        has_previous_solution_[i] ? plane.ProjectAlongGravity(p_world_previous_solution_[i]) : leg.p_plane_corrected;
    g_(2 * i) = -(w_corr.x() * leg.p_plane_corrected.x() + w_prev.x() * r_prev.x());
    g_(2 * i + 1) = -(w_corr.y() * leg.p_plane_corrected.y() + w_prev.y() * r_prev.y());
    leg.polygon_radius_m = PolygonRadius(leg.hip_height_m);
    const double apothem = leg.polygon_radius_m * std::cos(std::numbers::pi / num_edges);
    for (int k = 0; k < num_edges; ++k) {
      b_in_(i * num_edges + k) =
          -(apothem + normals_(k, 0) * leg.p_plane_hip.x() + normals_(k, 1) * leg.p_plane_hip.y());
    }
    leg.kinematic_limit_active = false;
  }

  // eq 3.7
  out->qp_status = qp_.Solve(g_, A_eq_, b_eq_, A_in_, b_in_, x_);
  out->qp_iterations = qp_.iterations();
  out->status = FootholdStatus::kOk;
  if (out->qp_status == qp::QpStatus::kOptimal) {
    for (const int id : qp_.active_set()) {
      if (id >= 0 && id < kNumLegs * num_edges) out->legs[id / num_edges].kinematic_limit_active = true;
    }
    for (int i = 0; i < kNumLegs; ++i) out->legs[i].p_plane_foothold = x_.segment<2>(2 * i);
  } else {
    out->status = FootholdStatus::kQpFallback;
    for (int i = 0; i < kNumLegs; ++i) {
      LegFoothold& leg = out->legs[i];
      leg.p_plane_foothold = PullIntoPolygon(leg.p_plane_corrected, leg.p_plane_hip, leg.polygon_radius_m, num_edges);
      leg.kinematic_limit_active = !leg.p_plane_foothold.isApprox(leg.p_plane_corrected);
    }
  }
  for (int i = 0; i < kNumLegs; ++i) {
    LegFoothold& leg = out->legs[i];
    leg.p_world_foothold = plane.PlanePointToWorld(leg.p_plane_foothold);
    p_world_previous_solution_[i] = leg.p_world_foothold;
    has_previous_solution_[i] = true;
  }
  return out->status;
}

}  // namespace stride::foothold
