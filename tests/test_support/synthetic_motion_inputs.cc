#include "test_support/synthetic_motion_inputs.h"

#include <Eigen/Geometry>
#include <random>

namespace stride::motion {

MotionInputs MakeSyntheticInputs(const gait::ContactSchedule& schedule, const SyntheticOptions& o) {
  MotionInputs in;
  in.schedule = schedule;
  in.v_ref = o.velocity;
  in.yaw_rate_ref = o.yaw_rate;
  const double tau = schedule.horizon;
  // regularizer: straight constant-velocity motion at the nominal height
  for (int i = 0; i <= 4; ++i) {
    const double t = tau * i / 4.0;
    PathKnot k;
    k.t = t;
    const double yaw = o.yaw_rate * t;
    const Eigen::Vector2d xy = Eigen::Rotation2Dd(0.5 * yaw) * (o.velocity * t);  // chord
    k.pose << xy.x(), xy.y(), o.ground_height + o.height, yaw, 0.0, 0.0;
    const Eigen::Vector2d v = Eigen::Rotation2Dd(yaw) * o.velocity;
    k.velocity << v.x(), v.y(), 0.0, o.yaw_rate, 0.0, 0.0;
    in.path.knots.push_back(k);
  }
  Vector6d pose0, vel0;
  in.path.Evaluate(0.0, &pose0, &vel0);
  in.zeta_init = pose0 + o.initial_offset;
  in.zeta_dot_init = vel0;

  // footholds: one per contiguous stance period of each leg
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> noise(-o.foothold_height_noise, o.foothold_height_noise);
  const size_t np = schedule.phases.size();
  in.p_plane_foot.assign(np, {});
  for (int leg = 0; leg < gait::kNumLegs; ++leg) {
    size_t p = 0;
    while (p < np) {
      if (!schedule.phases[p].stance[leg]) {
        in.p_plane_foot[p][leg].setZero();
        ++p;
        continue;
      }
      size_t q = p;
      while (q < np && schedule.phases[q].stance[leg]) ++q;
      const double t0 = schedule.phases[p].t_start;
      const double t1 = schedule.phases[q - 1].t_start + schedule.phases[q - 1].duration;
      Vector6d pose, vel;
      in.path.Evaluate(0.5 * (t0 + t1), &pose, &vel);
      const Eigen::Vector2d xy = pose.head<2>() + Eigen::Rotation2Dd(pose[3]) * o.nominal_foot[leg];
      const Eigen::Vector3d foot(xy.x(), xy.y(), o.ground_height + noise(rng));
      for (size_t r = p; r < q; ++r) in.p_plane_foot[r][leg] = foot;
      p = q;
    }
  }
  return in;
}

void ShiftForReplan(const MotionPlan& previous, double dt, MotionInputs* in) {
  Vector6d pos, vel;
  previous.Evaluate(dt, &pos, &vel, nullptr);
  const Eigen::Vector2d shift = pos.head<2>() - in->zeta_init.head<2>();
  for (PathKnot& k : in->path.knots) k.pose.head<2>() += shift;
  for (auto& feet : in->p_plane_foot) {
    for (auto& f : feet) f.head<2>() += shift;
  }
  in->zeta_init = pos;
  in->zeta_dot_init = vel;
  in->previous = &previous;
  in->previous_time_offset = dt;
}

}  // namespace stride::motion
