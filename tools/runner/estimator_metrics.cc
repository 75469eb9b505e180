#include "tools/runner/estimator_metrics.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "common/rotations.h"
#include "tools/runner/metrics.h"

namespace stride::runner {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

double Wrap(double a) { return std::remainder(a, 2.0 * M_PI); }

}  // namespace

EstimatorAccuracy ComputeEstimatorAccuracy(const Series& truth, const Series& ticks, double from_s) {
  EstimatorAccuracy a;
  if (ticks.rows.empty()) {
    a.not_scored = "no controller_ticks.csv rows (the controller never walked)";
    return a;
  }
  if (truth.rows.size() < 2) {
    a.not_scored = "no sim_log.csv truth";
    return a;
  }
  const int t = truth.Column("t"), px = truth.Column("px"), py = truth.Column("py"), pz = truth.Column("pz"),
            qw = truth.Column("qw"), qx = truth.Column("qx"), qy = truth.Column("qy"), qz = truth.Column("qz"),
            vx = truth.Column("vx"), vy = truth.Column("vy"), vz = truth.Column("vz");
  const int tt = ticks.Column("t"), epx = ticks.Column("est_px"), epy = ticks.Column("est_py"),
            epz = ticks.Column("est_pz"), evx = ticks.Column("est_vx"), evy = ticks.Column("est_vy"),
            evz = ticks.Column("est_vz"), yaw = ticks.Column("yaw"), pitch = ticks.Column("pitch"),
            roll = ticks.Column("roll");

  double sq_v = 0.0, sq_vh = 0.0, sq_rp = 0.0;
  Eigen::Vector3d e_p_start = Eigen::Vector3d::Zero(), e_p = Eigen::Vector3d::Zero();
  Eigen::Vector2d p_mark = Eigen::Vector2d::Zero(), p_last = Eigen::Vector2d::Zero();
  double e_yaw_start = 0.0, e_yaw = 0.0;  // unwrapped
  std::size_t i = 0;
  for (const auto& r : ticks.rows) {
    const double time = r[tt];
    if (time < from_s) continue;
    // the truth at the tick's stamp, between the two log rows around it (with realistic
    // sensors the stamp is the joints' sampling time, between two control periods)
    while (i + 1 < truth.rows.size() && truth.rows[i + 1][t] <= time) ++i;
    const bool last = i + 1 == truth.rows.size();
    if (time < truth.rows[i][t] || (last && time > truth.rows[i][t])) continue;  // outside the log
    const auto& g0 = truth.rows[i];
    const auto& g1 = truth.rows[last ? i : i + 1];
    const double s = last ? 0.0 : (time - g0[t]) / (g1[t] - g0[t]);
    const auto at = [&](int c) { return (1.0 - s) * g0[c] + s * g1[c]; };
    const Eigen::Vector3d p_true(at(px), at(py), at(pz)), v_true(at(vx), at(vy), at(vz));
    const Eigen::Quaterniond q_true = Eigen::Quaterniond(g0[qw], g0[qx], g0[qy], g0[qz])
                                          .normalized()
                                          .slerp(s, Eigen::Quaterniond(g1[qw], g1[qx], g1[qy], g1[qz]).normalized());
    const Eigen::Vector3d p_est(r[epx], r[epy], r[epz]), v_est(r[evx], r[evy], r[evz]);
    const common::ZyxAngles angles = common::ZyxFromQuat(q_true.w(), q_true.x(), q_true.y(), q_true.z());
    const Eigen::Vector3d dv = v_est - v_true;
    sq_v += dv.squaredNorm();
    sq_vh += dv.head<2>().squaredNorm();
    const double e_roll = Wrap(r[roll] - angles.roll), e_pitch = Wrap(r[pitch] - angles.pitch);
    sq_rp += 0.5 * (e_roll * e_roll + e_pitch * e_pitch);
    a.roll_pitch_max_deg =
        std::max({a.roll_pitch_max_deg, std::abs(e_roll) * kRadToDeg, std::abs(e_pitch) * kRadToDeg});
    const double e_yaw_now = Wrap(r[yaw] - angles.yaw);
    e_p = p_est - p_true;
    if (a.samples == 0) {
      a.from_s = time;
      e_p_start = e_p;
      e_yaw_start = e_yaw = e_yaw_now;
      p_mark = p_true.head<2>();
    } else {
      e_yaw += Wrap(e_yaw_now - e_yaw);
      // the path through points kDistanceStepM apart: the body's sway is not walking
      if ((p_true.head<2>() - p_mark).norm() >= kDistanceStepM) {
        a.distance_m += (p_true.head<2>() - p_mark).norm();
        p_mark = p_true.head<2>();
      }
    }
    p_last = p_true.head<2>();
    a.to_s = time;
    ++a.samples;
  }
  if (a.samples == 0) {
    a.not_scored = "no controller tick matches a sim_log.csv row after the settle time";
    return a;
  }
  a.distance_m += (p_last - p_mark).norm();
  a.velocity_rms_mps = std::sqrt(sq_v / a.samples);
  a.horizontal_velocity_rms_mps = std::sqrt(sq_vh / a.samples);
  a.roll_pitch_rms_deg = std::sqrt(sq_rp / a.samples) * kRadToDeg;
  const Eigen::Vector3d drift = e_p - e_p_start;
  a.horizontal_drift_m = drift.head<2>().norm();
  a.vertical_drift_m = std::abs(drift.z());
  a.yaw_drift_deg = (e_yaw - e_yaw_start) * kRadToDeg;
  const bool walked = a.distance_m >= kMinDriftDistanceM;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  a.horizontal_drift_fraction = walked ? a.horizontal_drift_m / a.distance_m : nan;
  a.vertical_drift_fraction = walked ? a.vertical_drift_m / a.distance_m : nan;
  a.yaw_drift_deg_per_m = walked ? std::abs(a.yaw_drift_deg) / a.distance_m : nan;
  return a;
}

}  // namespace stride::runner
