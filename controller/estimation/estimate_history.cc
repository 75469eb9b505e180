#include "estimation/estimate_history.h"

#include <Eigen/Geometry>

namespace stride::estimation {

const char* ToString(HistoryLookup lookup) {
  switch (lookup) {
    case HistoryLookup::kInterpolated: return "interpolated";
    case HistoryLookup::kExtrapolated: return "extrapolated";
    case HistoryLookup::kAfterNewest: return "after_newest";
    case HistoryLookup::kTooOld: return "too_old";
    case HistoryLookup::kEmpty: return "empty";
  }
  return "?";
}

void EstimateHistory::Push(std::int64_t stamp_ns, const model::BaseState& base, const model::Vector12& q,
                           const BaseCovariance* covariance, std::uint8_t stance_mask) {
  if (size_ > 0 && stamp_ns <= newest_stamp_ns()) Clear();
  int slot = (head_ + size_) % kEstimateHistoryCapacity;
  if (size_ == kEstimateHistoryCapacity) {
    slot = head_;  // the oldest goes
    head_ = (head_ + 1) % kEstimateHistoryCapacity;
  } else {
    ++size_;
  }
  TimedEstimate& e = ring_[slot];
  e.stamp_ns = stamp_ns;
  e.base = base;
  e.q = q;
  e.has_covariance = covariance != nullptr;
  e.covariance = covariance ? *covariance : BaseCovariance{};
  e.stance_mask = stance_mask;
}

HistoryLookup EstimateHistory::At(std::int64_t stamp_ns, TimedEstimate& out) const {
  if (size_ == 0) return HistoryLookup::kEmpty;
  if (stamp_ns < oldest_stamp_ns()) return HistoryLookup::kTooOld;
  if (stamp_ns >= newest_stamp_ns()) {
    out = Get(size_ - 1);
    if (stamp_ns == out.stamp_ns) return HistoryLookup::kInterpolated;
    if (stamp_ns - out.stamp_ns > kMaxExtrapolationNs) return HistoryLookup::kAfterNewest;
    const double dt = static_cast<double>(stamp_ns - out.stamp_ns) * 1e-9;
    const Eigen::Vector3d phi = out.base.omega_base * dt;
    const Eigen::Quaterniond q = Eigen::Quaterniond(out.base.quat_world_base[0], out.base.quat_world_base[1],
                                                    out.base.quat_world_base[2], out.base.quat_world_base[3])
                                     .normalized() *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(
                                     phi.norm(), phi.norm() > 0.0 ? phi.normalized() : Eigen::Vector3d::UnitX()));
    out.base.quat_world_base = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    out.base.p_world_base += dt * out.base.v_world_base;
    out.stamp_ns = stamp_ns;
    return HistoryLookup::kExtrapolated;
  }
  // newest first: frames are recent
  int i = size_ - 2;
  while (Get(i).stamp_ns > stamp_ns) --i;
  const TimedEstimate& a = Get(i);
  const TimedEstimate& b = Get(i + 1);
  const double s = static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  out = Interpolate(a, b, s, stamp_ns);
  return HistoryLookup::kInterpolated;
}

TimedEstimate Interpolate(const TimedEstimate& a, const TimedEstimate& b, double s, std::int64_t stamp_ns) {
  TimedEstimate out;
  out.stamp_ns = stamp_ns;
  const auto lerp = [s](const auto& x, const auto& y) { return ((1.0 - s) * x + s * y).eval(); };
  out.base.p_world_base = lerp(a.base.p_world_base, b.base.p_world_base);
  out.base.v_world_base = lerp(a.base.v_world_base, b.base.v_world_base);
  out.base.omega_base = lerp(a.base.omega_base, b.base.omega_base);
  const Eigen::Quaterniond qa(a.base.quat_world_base[0], a.base.quat_world_base[1], a.base.quat_world_base[2],
                              a.base.quat_world_base[3]);
  const Eigen::Quaterniond qb(b.base.quat_world_base[0], b.base.quat_world_base[1], b.base.quat_world_base[2],
                              b.base.quat_world_base[3]);
  const Eigen::Quaterniond q = qa.normalized().slerp(s, qb.normalized());  // the shorter arc
  out.base.quat_world_base = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
  out.q = lerp(a.q, b.q);
  out.stance_mask = s <= 0.0 ? a.stance_mask : s >= 1.0 ? b.stance_mask : a.stance_mask & b.stance_mask;
  out.has_covariance = a.has_covariance && b.has_covariance;
  if (out.has_covariance) {
    out.covariance.p_world_base = lerp(a.covariance.p_world_base, b.covariance.p_world_base);
    out.covariance.v_world_base = lerp(a.covariance.v_world_base, b.covariance.v_world_base);
    out.covariance.theta_base = lerp(a.covariance.theta_base, b.covariance.theta_base);
  }
  return out;
}

}  // namespace stride::estimation
