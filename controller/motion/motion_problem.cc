#include "motion/motion_problem.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "motion/kinematic_constraint.h"

namespace stride::motion {

void PathRegularizer::Evaluate(double t, Vector6d* pose, Vector6d* velocity) const {
  if (knots.size() == 1 || t <= knots.front().t) {
    *pose = knots.front().pose;
    *velocity = knots.front().velocity;
    return;
  }
  if (t >= knots.back().t) {
    *pose = knots.back().pose;
    *velocity = knots.back().velocity;
    return;
  }
  size_t i = 1;
  while (knots[i].t < t) ++i;
  const PathKnot& a = knots[i - 1];
  const PathKnot& b = knots[i];
  const double w = (t - a.t) / (b.t - a.t);
  *pose = (1 - w) * a.pose + w * b.pose;
  *velocity = (1 - w) * a.velocity + w * b.velocity;
}

void MotionPlan::Evaluate(double t, Vector6d* pos, Vector6d* vel, Vector6d* acc) const {
  t = std::clamp(t, 0.0, duration());
  int k = 0;
  while (k + 1 < num_splines() && junction_times[k + 1] < t) ++k;
  const double T = junction_times[k + 1] - junction_times[k];
  const SplineBasis b = EvaluateBasis(T, t - junction_times[k]);
  for (int d = 0; d < kNumDofs; ++d) {
    Vector6d y;
    y << states.block<3, 1>(3 * d, k), states.block<3, 1>(3 * d, k + 1);
    if (pos) (*pos)[d] = b.pos.dot(y);
    if (vel) (*vel)[d] = b.vel.dot(y);
    if (acc) (*acc)[d] = b.acc.dot(y);
  }
}

Vector6d MotionPlan::Coefficients(int k, int d) const {
  Vector6d y;
  y << states.block<3, 1>(3 * d, k), states.block<3, 1>(3 * d, k + 1);
  return MonomialCoefficients(junction_times[k + 1] - junction_times[k], y);
}

Vector6d MotionProblem::Local(const Eigen::VectorXd& x, int d, int k) const {
  Vector6d y;
  if (d < k_) {
    y = x.segment<6>(Column(d, k, 0));  // junctions k and k+1 are adjacent in x
  } else {
    y << base_states_.block<3, 1>(3 * d, k), base_states_.block<3, 1>(3 * d, k + 1);
  }
  return y;
}

void MotionProblem::SamplePose(const Eigen::VectorXd& x, const Sample& s, Vector6d* pos, Vector6d* vel,
                               Vector6d* acc) const {
  for (int d = 0; d < kNumDofs; ++d) {
    const Vector6d y = Local(x, d, s.segment);
    if (pos) (*pos)[d] = s.basis.pos.dot(y);
    if (vel) (*vel)[d] = s.basis.vel.dot(y);
    if (acc) (*acc)[d] = s.basis.acc.dot(y);
  }
}

void MotionProblem::RowPose(const Eigen::VectorXd& x, int row, Vector6d* zeta, Vector6d* zeta_ddot) const {
  SamplePose(x, samples_[rows_[row].sample], zeta, nullptr, zeta_ddot);
}

void MotionProblem::HessianProduct(const Eigen::VectorXd& x, Eigen::VectorXd* y) const {
  y->resize(n_);
  int s = 0;
  for (const int size : hessian_blocks_) {
    if (size == 1) {
      (*y)[s] = Q_(s, s) * x[s];
    } else {
      y->segment(s, size).noalias() = Q_.block(s, s, size, size) * x.segment(s, size);
    }
    s += size;
  }
}

double MotionProblem::Objective(const Eigen::VectorXd& x) const {
  Eigen::VectorXd work(n_);
  return Objective(x, &work);
}

double MotionProblem::Objective(const Eigen::VectorXd& x, Eigen::VectorXd* work) const {
  HessianProduct(x, work);
  return 0.5 * x.dot(*work) + c_.dot(x) + f0_;
}

void MotionProblem::ObjectiveGradient(const Eigen::VectorXd& x, Eigen::VectorXd* grad) const {
  HessianProduct(x, grad);
  *grad += c_;
}

void MotionProblem::EvaluateConstraints(const Eigen::VectorXd& x, Eigen::VectorXd* h, Eigen::VectorXd* jac,
                                        bool weighted) const {
  int last_sample = -1;
  Vector6d zeta, zeta_ddot, dz, dzdd;
  const Vector6d& W = config_.kinematic_weights;
  const double dmin2 = config_.d_min * config_.d_min, dmax2 = config_.d_max * config_.d_max;
  for (int i = 0; i < m_; ++i) {
    const Row& r = rows_[i];
    const Sample& s = samples_[r.sample];
    if (r.sample != last_sample) {
      SamplePose(x, s, &zeta, nullptr, &zeta_ddot);
      last_sample = r.sample;
    }
    double v = 0.0;
    int p = row_ptr_[i];
    switch (r.type) {
      case RowType::kPathUpper:
      case RowType::kPathLower: {
        const double sign = r.type == RowType::kPathUpper ? -1.0 : 1.0;
        v = sign * (zeta[r.dof] - s.pi_pos[r.dof]);
        if (jac) {
          for (int j = 0; j < 6; ++j) (*jac)[p++] = sign * s.basis.pos[j];
        }
        break;
      }
      case RowType::kZmp: {
        v = ZmpRow(zmp_model_, r.edge, zeta, zeta_ddot, jac ? &dz : nullptr, jac ? &dzdd : nullptr);
        if (jac) {
          for (int d = 0; d < k_; ++d) {
            for (int j = 0; j < 6; ++j) {
              (*jac)[p++] = dz[d] * s.basis.pos[j] + dzdd[d] * s.basis.acc[j];
            }
          }
        }
        break;
      }
      case RowType::kKinematicMin:
      case RowType::kKinematicMax: {
        const double hk = HipFootDistanceSquared(zeta, config_.p_com_hip[r.leg], r.foot, jac ? &dz : nullptr);
        const double sign = r.type == RowType::kKinematicMin ? 1.0 : -1.0;
        v = r.type == RowType::kKinematicMin ? hk - dmin2 : dmax2 - hk;
        if (jac) {
          if (weighted) dz = dz.cwiseProduct(W);  // eq 4.32
          for (int d = 0; d < k_; ++d) {
            for (int j = 0; j < 6; ++j) (*jac)[p++] = sign * dz[d] * s.basis.pos[j];
          }
        }
        break;
      }
    }
    if (r.slack >= 0) {
      v += x[r.slack];
      if (jac) (*jac)[p++] = 1.0;
    }
    (*h)[i] = v;
  }
}

void MotionProblem::AddConstraintHessian(const Eigen::VectorXd& x, const Eigen::VectorXd& lambda,
                                         Eigen::MatrixXd* H) const {
  Vector6d zeta, zeta_ddot;
  Matrix6d Hk;
  for (int i = 0; i < m_; ++i) {
    const Row& r = rows_[i];
    if (lambda[i] == 0.0) continue;
    if (r.type == RowType::kPathUpper || r.type == RowType::kPathLower) continue;
    const Sample& s = samples_[r.sample];
    const int base = row_ptr_[i];
    const int* cols = &col_index_[base];
    if (r.type == RowType::kZmp) {
      const Matrix6d C = ZmpCrossHessian(zmp_model_, r.edge);
      for (int a = 0; a < k_; ++a) {
        for (int b = 0; b < k_; ++b) {
          if (C(a, b) == 0.0) continue;
          // d2h/(dy_a,i dy_b,j) += C(a,b) B0_i B2_j, symmetrised
          for (int ii = 0; ii < 6; ++ii) {
            for (int jj = 0; jj < 6; ++jj) {
              const double v = lambda[i] * C(a, b) * s.basis.pos[ii] * s.basis.acc[jj];
              (*H)(cols[6 * a + ii], cols[6 * b + jj]) += v;
              (*H)(cols[6 * b + jj], cols[6 * a + ii]) += v;
            }
          }
        }
      }
    } else {
      SamplePose(x, s, &zeta, nullptr, &zeta_ddot);
      HipFootDistanceSquared(zeta, config_.p_com_hip[r.leg], r.foot, nullptr, &Hk);
      const double sign = r.type == RowType::kKinematicMin ? 1.0 : -1.0;
      for (int a = 0; a < k_; ++a) {
        for (int b = 0; b < k_; ++b) {
          const double hab = sign * lambda[i] * Hk(a, b);
          for (int ii = 0; ii < 6; ++ii) {
            for (int jj = 0; jj < 6; ++jj) {
              (*H)(cols[6 * a + ii], cols[6 * b + jj]) += hab * s.basis.pos[ii] * s.basis.pos[jj];
            }
          }
        }
      }
    }
  }
}

void MotionProblem::ScatterJacobian(const Eigen::VectorXd& values, Eigen::MatrixXd* J) const {
  for (int i = 0; i < m_; ++i) {
    for (int p = row_ptr_[i]; p < row_ptr_[i + 1]; ++p) (*J)(i, col_index_[p]) = values[p];
  }
}

double MotionProblem::MaxViolation(const Eigen::VectorXd& x, const Eigen::VectorXd& h) const {
  Eigen::VectorXd work(b_eq_.size());
  return MaxViolation(x, h, &work);
}

double MotionProblem::MaxViolation(const Eigen::VectorXd& x, const Eigen::VectorXd& h, Eigen::VectorXd* work_eq) const {
  double v = 0.0;
  if (b_eq_.size() > 0) {
    work_eq->noalias() = A_eq_ * x;
    *work_eq -= b_eq_;
    v = work_eq->cwiseAbs().maxCoeff();
  }
  for (int i = 0; i < n_; ++i) v = std::max({v, lb_[i] - x[i], x[i] - ub_[i]});
  for (int i = 0; i < m_; ++i) v = std::max(v, -h[i]);
  return v;
}

void MotionProblem::ExtractPlan(const Eigen::VectorXd& x, MotionPlan* plan) const {
  plan->junction_times = junction_times_;
  plan->states = base_states_;
  for (int d = 0; d < k_; ++d) {
    for (int j = 0; j < nj_; ++j) plan->states.block<3, 1>(3 * d, j) = x.segment<3>(Column(d, j, 0));
  }
}

void MotionProblem::InitialGuess(const MotionPlan* warm, double offset, Eigen::VectorXd* x) const {
  x->setZero(n_);
  for (int d = 0; d < k_; ++d) {
    for (int j = 0; j < nj_; ++j) {
      Eigen::Vector3d s = base_states_.block<3, 1>(3 * d, j);
      const double t = junction_times_[j] + offset;
      if (warm != nullptr && t >= 0.0 && t <= warm->duration()) {
        Vector6d p, v, a;
        warm->Evaluate(t, &p, &v, &a);
        s << p[d], v[d], a[d];
      }
      x->segment<3>(Column(d, j, 0)) = s;
    }
  }
  for (int d = 0; d < k_; ++d) {  // keep the final position inside its box
    const int col = Column(d, nj_ - 1, 0);
    (*x)[col] = std::clamp((*x)[col], lb_[col], ub_[col]);
  }
  // smallest slacks that satisfy their rows
  if (slack_end_ == slack_begin_) return;
  Eigen::VectorXd h(m_);
  EvaluateConstraints(*x, &h, nullptr);
  for (int i = 0; i < m_; ++i) {
    const int s = rows_[i].slack;
    if (s >= 0) (*x)[s] = std::max((*x)[s], -h[i] + 1e-9);
  }
}

}  // namespace stride::motion
