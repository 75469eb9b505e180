// MotionProblem::Setup (motion_problem.h) in its steps: splines, variables, objective,
// bounds, equalities, inequality rows and the Jacobian's pattern. The evaluation
// functions (no allocation) are in motion_problem.cc.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "motion/motion_problem.h"

namespace stride::motion {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

void MotionProblem::Setup(const MotionConfig& config, const MotionInputs& in) {
  Validate(config);
  config_ = config;
  if (in.p_com_hip) {
    for (const Eigen::Vector3d& v : *in.p_com_hip) {
      if (!v.allFinite()) throw std::invalid_argument("motion: a measured CoM -> hip vector is not finite");
    }
    config_.p_com_hip = *in.p_com_hip;
  }
  zmp_model_.mass = config.mass;
  zmp_model_.gravity = config.gravity;
  zmp_model_.inertia = config.inertia;
  const gait::ContactSchedule& sched = in.schedule;
  if (sched.phases.empty()) throw std::invalid_argument("motion: empty contact schedule");
  if (in.p_plane_foot.size() != sched.phases.size()) {
    throw std::invalid_argument("motion: need one foothold set per contact phase");
  }
  if (in.path.knots.empty()) throw std::invalid_argument("motion: empty path regularizer");
  k_ = NumActiveDofs(config.dofs);
  if (sched.has_full_flight() && k_ < 3) {
    throw std::invalid_argument("motion: full-flight phases need z optimised (dofs xyz or all), got dofs xy");
  }

  counts_ = ProblemCounts{};  // every step below adds its counts
  SetupSplines(config, in);
  SetupVariables(config);
  samples_.clear();  // the objective's samples first, then the inequality rows'
  SetupObjective(config, in);
  SetupBounds(config);
  SetupEqualities(config, sched);
  SetupInequalities(config, in);
  counts_.variables = n_;
  counts_.slacks = slack_end_ - slack_begin_;
  counts_.splines = n_splines_;
}

void MotionProblem::SetupSplines(const MotionConfig& config, const MotionInputs& in) {
  const gait::ContactSchedule& sched = in.schedule;
  // splines: every contact phase split into equal parts no longer than max_spline_duration
  junction_times_.assign(1, 0.0);
  durations_.clear();
  segment_phase_.clear();
  for (size_t p = 0; p < sched.phases.size(); ++p) {
    const double D = sched.phases[p].duration;
    const int parts = std::max(1, static_cast<int>(std::ceil(D / config.max_spline_duration - 1e-9)));
    for (int i = 0; i < parts; ++i) {
      durations_.push_back(D / parts);
      junction_times_.push_back(junction_times_.back() + D / parts);
      segment_phase_.push_back(static_cast<int>(p));
    }
  }
  n_splines_ = static_cast<int>(durations_.size());
  nj_ = n_splines_ + 1;

  // regularizer junction states (acceleration 0); the fixed DoFs follow them
  base_states_.setZero(3 * kNumDofs, nj_);
  for (int j = 0; j < nj_; ++j) {
    Vector6d pose, vel;
    in.path.Evaluate(junction_times_[j], &pose, &vel);
    for (int d = 0; d < kNumDofs; ++d) {
      base_states_(3 * d, j) = pose[d];
      base_states_(3 * d + 1, j) = vel[d];
    }
  }
}

void MotionProblem::SetupVariables(const MotionConfig& config) {
  // variables: junction states of the coupled DoFs, slacks, then the separable yaw block.
  // Yaw enters no ZMP row (M_z is not used) and no QP row of the kinematic constraints
  // when its weight W_yaw is 0 (eq 4.32): then it only has its own objective, bounds and
  // free-fall equalities, and the SQP solves it apart (sqp_solver.h).
  yaw_separable_ = k_ == kNumDofs && (!config.kinematic_constraints ||
                                      (config.kinematic_weights[3] == 0.0 && !config.sqp.constraint_hessian));
  {
    int base = 0;
    for (int d = 0; d < k_; ++d) {
      if (yaw_separable_ && d == 3) continue;
      block_base_[d] = base;
      base += 3 * nj_;
    }
  }
  int n = (k_ - (yaw_separable_ ? 1 : 0)) * nj_ * 3;
  slack_begin_ = n;
  std::fill(std::begin(slack_path_), std::end(slack_path_), -1);
  if (config.path_deviation_slacks) {
    for (int d : {2, 4, 5}) {
      if (d < k_) slack_path_[d] = n++;
    }
  }
  slack_zmp_ = config.soft_zmp_rows > 0 ? n++ : -1;
  slack_kin_ = (config.kinematic_constraints && config.soft_kinematic_rows > 0) ? n++ : -1;
  slack_end_ = n;
  if (yaw_separable_) {
    block_base_[3] = n;
    n += 3 * nj_;
  }
  n_ = n;
  hessian_blocks_.assign(k_ - (yaw_separable_ ? 1 : 0), 3 * nj_);
  hessian_blocks_.insert(hessian_blocks_.end(), slack_end_ - slack_begin_, 1);
  if (yaw_separable_) hessian_blocks_.push_back(3 * nj_);
}

void MotionProblem::SetupObjective(const MotionConfig& config, const MotionInputs& in) {
  Q_.setZero(n_, n_);
  c_.setZero(n_);
  f0_ = 0.0;
  AddAccelerationCost(config);
  AddTrackingCost(config, in);
  AddBoundaryStateCost(config, in);
  AddSlackPenalties(config);
}

void MotionProblem::AddAccelerationCost(const MotionConfig& config) {
  Matrix6d A;  // same for every DoF, and for the splines of one phase
  for (int k = 0; k < n_splines_; ++k) {
    if (k == 0 || durations_[k] != durations_[k - 1]) A = AccelerationHessianJunction(durations_[k]);
    for (int d = 0; d < k_; ++d) {
      const int c0 = Column(d, k, 0);
      Q_.block<6, 6>(c0, c0) += (2.0 * config.w_acceleration[d]) * A;
    }
  }
}

void MotionProblem::AddTrackingCost(const MotionConfig& config, const MotionInputs& in) {
  std::vector<int> objective_samples;
  for (int k = 0; k < n_splines_; ++k) {
    const int N = config.objective_samples;
    for (int i = 0; i < N; ++i) {
      const int same = k > 0 ? objective_samples[(k - 1) * N + i] : -1;
      objective_samples.push_back(AddSample(k, durations_[k] * (i + 0.5) / N, same));
    }
  }
  for (const int si : objective_samples) {
    const Sample& s = samples_[si];
    const double dt = durations_[s.segment] / config.objective_samples;
    Vector6d pi_vel = Vector6d::Zero();
    for (int d = 0; d < k_; ++d) {
      Vector6d y;
      y << base_states_.block<3, 1>(3 * d, s.segment), base_states_.block<3, 1>(3 * d, s.segment + 1);
      pi_vel[d] = s.basis.vel.dot(y);
    }
    Vector6d prev_pos, prev_vel;
    const bool has_prev = in.previous != nullptr && s.t_global + in.previous_time_offset <= in.previous->duration() &&
                          s.t_global + in.previous_time_offset >= 0.0;
    if (has_prev) {
      in.previous->Evaluate(s.t_global + in.previous_time_offset, &prev_pos, &prev_vel, nullptr);
    }
    // sum of w (b' y - target)^2 over the terms of each DoF on its local states y: the
    // position terms (path, previous) share b = basis.pos, the velocity terms basis.vel,
    // so Q gets w_pos b_p b_p' + w_vel b_v b_v' (outer products once per sample)
    const Matrix6d P = s.basis.pos * s.basis.pos.transpose();
    const Matrix6d V = s.basis.vel * s.basis.vel.transpose();
    for (int d = 0; d < k_; ++d) {
      double w_pos = dt * config.w_path_pos[d], w_vel = dt * config.w_path_vel[d];
      double wt_pos = w_pos * s.pi_pos[d], wt_vel = w_vel * pi_vel[d];  // sum w target
      f0_ += wt_pos * s.pi_pos[d] + wt_vel * pi_vel[d];
      if (has_prev) {
        const double wp = dt * config.w_previous_pos[d], wv = dt * config.w_previous_vel[d];
        w_pos += wp;
        w_vel += wv;
        wt_pos += wp * prev_pos[d];
        wt_vel += wv * prev_vel[d];
        f0_ += wp * prev_pos[d] * prev_pos[d] + wv * prev_vel[d] * prev_vel[d];
      }
      const int c0 = Column(d, s.segment, 0);  // the 6 local states are consecutive
      Q_.block<6, 6>(c0, c0) += (2.0 * w_pos) * P + (2.0 * w_vel) * V;
      c_.segment<6>(c0) -= (2.0 * wt_pos) * s.basis.pos + (2.0 * wt_vel) * s.basis.vel;
    }
  }
}

void MotionProblem::AddBoundaryStateCost(const MotionConfig& config, const MotionInputs& in) {
  const double tau = junction_times_.back();
  // initial (eq 4.11) and final (eq 4.12-4.13) state
  Vector6d pi_f, pi_dot_f;
  in.path.Evaluate(tau, &pi_f, &pi_dot_f);
  const double yaw_f = tau * in.yaw_rate_ref;
  const Eigen::Rotation2Dd R_f(yaw_f);
  const Eigen::Vector2d v_f = R_f * in.v_ref;
  zeta_final_ = pi_f;
  zeta_final_.head<2>() = in.zeta_init.head<2>() + R_f * (tau * in.v_ref);
  Vector6d zeta_dot_final = pi_dot_f;
  zeta_dot_final.head<2>() = v_f;
  zeta_dot_final[3] = in.yaw_rate_ref;
  for (int d = 0; d < k_; ++d) {
    AddJunctionSquare(d, 0, 0, in.zeta_init[d], config.w_initial_pos[d]);
    AddJunctionSquare(d, 0, 1, in.zeta_dot_init[d], config.w_initial_vel[d]);
    AddJunctionSquare(d, nj_ - 1, 0, zeta_final_[d], config.w_final_pos[d]);
    AddJunctionSquare(d, nj_ - 1, 1, zeta_dot_final[d], config.w_final_vel[d]);
  }
}

void MotionProblem::AddSlackPenalties(const MotionConfig& config) {
  // slack penalties (eq 4.18, eq 4.33)
  for (int d = 0; d < kNumDofs; ++d) {
    if (slack_path_[d] >= 0) {
      Q_(slack_path_[d], slack_path_[d]) += 2.0 * config.path_penalty.lambda_quad;
      c_[slack_path_[d]] += config.path_penalty.lambda_lin;
    }
  }
  for (const int s : {slack_zmp_, slack_kin_}) {
    if (s < 0) continue;
    Q_(s, s) += 2.0 * config.soft_penalty.lambda_quad;
    c_[s] += config.soft_penalty.lambda_lin;
  }
}

void MotionProblem::SetupBounds(const MotionConfig& config) {
  lb_.setConstant(n_, -kInf);
  ub_.setConstant(n_, kInf);
  for (int d = 0; d < k_; ++d) {
    const int col = Column(d, nj_ - 1, 0);
    lb_[col] = zeta_final_[d] - config.final_box[d];
    ub_[col] = zeta_final_[d] + config.final_box[d];
    counts_.bounds += 2;
  }
  for (int s = slack_begin_; s < slack_end_; ++s) {
    lb_[s] = 0.0;
    counts_.bounds += 1;
  }
}

void MotionProblem::SetupEqualities(const MotionConfig& config, const gait::ContactSchedule& sched) {
  // rows of a separable yaw block come last (they touch only its columns)
  std::vector<Eigen::VectorXd> eq_rows, eq_rows_yaw;
  std::vector<double> eq_rhs, eq_rhs_yaw;
  int eq_dof = 0;
  auto add_eq = [&](std::initializer_list<std::pair<int, double>> entries, double rhs) {
    Eigen::VectorXd row = Eigen::VectorXd::Zero(n_);
    for (const auto& [col, v] : entries) row[col] += v;
    const bool yaw = yaw_separable_ && eq_dof == 3;
    (yaw ? eq_rows_yaw : eq_rows).push_back(row);
    (yaw ? eq_rhs_yaw : eq_rhs).push_back(rhs);
  };
  std::vector<char> acc_fixed(nj_, 0);
  for (int k = 0; k < n_splines_; ++k) {
    if (!sched.phases[segment_phase_[k]].full_flight()) continue;
    const double T = durations_[k];
    for (int d = 0; d < k_; ++d) {
      eq_dof = d;
      const double g = d == 2 ? -config.gravity : 0.0;
      for (const int j : {k, k + 1}) {
        if (acc_fixed[j] & (1 << d)) continue;
        acc_fixed[j] |= (1 << d);
        add_eq({{Column(d, j, 2), 1.0}}, g);
      }
      add_eq({{Column(d, k + 1, 0), 1.0}, {Column(d, k, 0), -1.0}, {Column(d, k, 1), -T}}, 0.5 * g * T * T);
      add_eq({{Column(d, k + 1, 1), 1.0}, {Column(d, k, 1), -1.0}}, g * T);
    }
  }
  separable_equalities_ = static_cast<int>(eq_rows_yaw.size());
  eq_rows.insert(eq_rows.end(), eq_rows_yaw.begin(), eq_rows_yaw.end());
  eq_rhs.insert(eq_rhs.end(), eq_rhs_yaw.begin(), eq_rhs_yaw.end());
  A_eq_.setZero(static_cast<int>(eq_rows.size()), n_);
  b_eq_.resize(static_cast<int>(eq_rows.size()));
  for (size_t i = 0; i < eq_rows.size(); ++i) {
    A_eq_.row(i) = eq_rows[i].transpose();
    b_eq_[i] = eq_rhs[i];
  }
  counts_.equalities = static_cast<int>(eq_rows.size());
}

void MotionProblem::SetupInequalities(const MotionConfig& config, const MotionInputs& in) {
  rows_.clear();
  AddPathRows(config);
  AddZmpRows(config, in);
  AddKinematicRows(config, in);
  m_ = static_cast<int>(rows_.size());
  SetupJacobianPattern();
}

void MotionProblem::AddPathRows(const MotionConfig& config) {
  std::vector<int> path_samples;  // path deviation (eq 4.17): junction-aligned samples
  const bool any_path_rows = slack_path_[2] >= 0 || slack_path_[4] >= 0 || slack_path_[5] >= 0;
  for (int k = 0; any_path_rows && k < n_splines_; ++k) {
    const int N = config.path_deviation_samples;
    for (int i = 0; i < N; ++i) {
      const int same = k > 0 ? path_samples[(k - 1) * N + i] : -1;
      path_samples.push_back(AddSample(k, durations_[k] * i / N, same));
    }
  }
  if (any_path_rows) path_samples.push_back(AddSample(n_splines_ - 1, durations_[n_splines_ - 1]));
  for (const int si : path_samples) {
    for (int d : {2, 4, 5}) {
      if (slack_path_[d] < 0) continue;
      for (const RowType t : {RowType::kPathUpper, RowType::kPathLower}) {
        Row r;
        r.type = t;
        r.sample = si;
        r.slack = slack_path_[d];
        r.dof = d;
        rows_.push_back(r);
        ++counts_.path_rows;
      }
    }
  }
}

void MotionProblem::AddZmpRows(const MotionConfig& config, const MotionInputs& in) {
  const gait::ContactSchedule& sched = in.schedule;
  int soft_zmp_left = config.soft_zmp_rows;
  std::vector<int> zmp_like(config.zmp_samples, -1);  // previous spline's sample i (basis reuse)
  for (int k = 0; k < n_splines_; ++k) {              // ZMP (eq 4.21)
    const int p = segment_phase_[k];
    const gait::ContactPhase& ph = sched.phases[p];
    if (ph.full_flight()) continue;
    Eigen::Vector2d feet[gait::kNumLegs];
    int nf = 0;
    for (int leg = 0; leg < gait::kNumLegs; ++leg) {
      if (ph.stance[leg]) feet[nf++] = in.p_plane_foot[p][leg].head<2>();
    }
    const SupportPolygon poly =
        MakeSupportPolygon(feet, nf, config.zmp_margin, config.line_half_width, config.point_half_width);
    const bool after_flight = k > 0 && sched.phases[segment_phase_[k - 1]].full_flight();
    for (int i = 0; i < config.zmp_samples; ++i) {
      if (i == 0 && after_flight) continue;  // F = 0 at touch-down after free fall
      const int si = AddSample(k, durations_[k] * i / config.zmp_samples, zmp_like[i]);
      zmp_like[i] = si;
      const bool soft = soft_zmp_left > 0;
      if (soft) --soft_zmp_left;
      for (int e = 0; e < poly.num_edges; ++e) {
        Row r;
        r.type = RowType::kZmp;
        r.sample = si;
        r.slack = soft ? slack_zmp_ : -1;
        r.edge = poly.edges[e];
        rows_.push_back(r);
        ++counts_.zmp_rows;
      }
    }
  }
}

void MotionProblem::AddKinematicRows(const MotionConfig& config, const MotionInputs& in) {
  const gait::ContactSchedule& sched = in.schedule;
  if (config.kinematic_constraints) {  // kinematic (eq 4.22, eq 4.33)
    int soft_left = config.soft_kinematic_rows;
    std::vector<int> kin_like(config.kinematic_samples, -1);  // basis reuse, as for ZMP
    for (int k = 0; k < n_splines_; ++k) {
      const int p = segment_phase_[k];
      const gait::ContactPhase& ph = sched.phases[p];
      for (int i = 0; i < config.kinematic_samples; ++i) {
        int si = -1;
        for (int leg = 0; leg < gait::kNumLegs; ++leg) {
          if (!ph.stance[leg]) continue;
          if (si < 0) {
            si = AddSample(k, durations_[k] * i / config.kinematic_samples, kin_like[i]);
            kin_like[i] = si;
          }
          for (const RowType t : {RowType::kKinematicMin, RowType::kKinematicMax}) {
            Row r;
            r.type = t;
            r.sample = si;
            r.leg = leg;
            r.foot = in.p_plane_foot[p][leg];
            if (soft_left > 0) {
              r.slack = slack_kin_;
              --soft_left;
            }
            rows_.push_back(r);
            ++counts_.kinematic_rows;
          }
        }
      }
    }
  }
}

void MotionProblem::SetupJacobianPattern() {
  // CSR pattern: the local states of every optimised DoF, then the slack
  // (the 6 local states of (d, seg) are consecutive columns)
  row_ptr_.resize(m_ + 1);
  row_ptr_[0] = 0;
  for (int i = 0; i < m_; ++i) {
    const Row& r = rows_[i];
    const bool path = r.type == RowType::kPathUpper || r.type == RowType::kPathLower;
    row_ptr_[i + 1] = row_ptr_[i] + (path ? 6 : 6 * k_) + (r.slack >= 0 ? 1 : 0);
  }
  col_index_.resize(row_ptr_[m_]);
  for (int i = 0; i < m_; ++i) {
    const Row& r = rows_[i];
    const int seg = samples_[r.sample].segment;
    int* out = col_index_.data() + row_ptr_[i];
    const bool path = r.type == RowType::kPathUpper || r.type == RowType::kPathLower;
    for (int d = path ? r.dof : 0; d < (path ? r.dof + 1 : k_); ++d) {
      const int c0 = Column(d, seg, 0);
      for (int j = 0; j < 6; ++j) *out++ = c0 + j;
    }
    if (r.slack >= 0) *out = r.slack;
  }
}

int MotionProblem::AddSample(int segment, double t_local, int same_basis) {
  Sample s;
  s.segment = segment;
  s.t_local = t_local;
  s.t_global = junction_times_[segment] + t_local;
  // the basis depends on (duration, t_local) only: splines of one phase share it
  const bool reuse = same_basis >= 0 && samples_[same_basis].t_local == t_local &&
                     durations_[samples_[same_basis].segment] == durations_[segment];
  s.basis = reuse ? samples_[same_basis].basis : EvaluateBasis(durations_[segment], t_local);
  for (int d = 0; d < kNumDofs; ++d) {
    Vector6d y;
    y << base_states_.block<3, 1>(3 * d, segment), base_states_.block<3, 1>(3 * d, segment + 1);
    s.pi_pos[d] = s.basis.pos.dot(y);
  }
  samples_.push_back(s);
  return static_cast<int>(samples_.size()) - 1;
}

void MotionProblem::AddJunctionSquare(int d, int j, int component, double target, double w) {
  if (w == 0.0) return;
  const int col = Column(d, j, component);
  Q_(col, col) += 2.0 * w;
  c_[col] += -2.0 * w * target;
  f0_ += w * target * target;
}

}  // namespace stride::motion
