// The recent past of the state estimate, so that a measurement stamped in the past (a
// depth frame's exposure, which reaches the controller tens of milliseconds after it was
// taken on a real camera) is used with the estimate of its own time, not the latest one.
//
// A fixed ring of the last kEstimateHistoryCapacity estimates (0.32 s at 400 Hz), each
// with its stamp, the base state, the joint positions and, where the estimator has one,
// the base covariance, and the stance feet (a bit per leg). At(stamp) interpolates between the two estimates around the
// stamp: linearly in position, velocity, rates, joints and covariance (a convex combination of covariances is one),
// spherically (slerp) in orientation. A stamp at most kMaxExtrapolationNs after the newest estimate gets the newest
// moved on at its velocity and body rate (kExtrapolated: with realistic sensors a state is stamped with its joints'
// sampling time, a millisecond before the depth frame exposed at the same instant); a
// stamp later than that gets the newest as it is (kAfterNewest: the caller may count it);
// a stamp before the oldest gets nothing (kTooOld), nor does an empty history (kEmpty).
//
// Push stamps must increase; a stamp not after the newest (time went back: a new run)
// empties the history first.
// Real-time safe: Push, At and Clear do not allocate, lock or throw. One thread.
#pragma once

#include <array>
#include <cstdint>

#include "estimation/state_estimator.h"
#include "model/robot_model.h"

namespace stride::estimation {

inline constexpr int kEstimateHistoryCapacity = 128;            // estimates kept: 0.32 s at 400 Hz
inline constexpr std::int64_t kMaxExtrapolationNs = 5'000'000;  // [ns] two control periods

// One estimate at one time.
struct TimedEstimate {
  std::int64_t stamp_ns = 0;  // time of the estimate (the state's stamp) [ns]
  model::BaseState base;
  model::Vector12 q = model::Vector12::Zero();  // measured joint positions [rad]
  bool has_covariance = false;                  // the estimator gave one (ground truth has none)
  BaseCovariance covariance;
  // bit l set: leg l (LF RF LH RH) stood on the ground at this time (interpolated strictly
  // between two estimates: at both)
  std::uint8_t stance_mask = 0;
};

enum class HistoryLookup {
  kInterpolated,  // the stamp lies between two estimates (or on one)
  kExtrapolated,  // at most kMaxExtrapolationNs after the newest: the newest moved on to it
  kAfterNewest,   // later still: the newest was given as it is
  kTooOld,        // the stamp is before the oldest estimate kept: nothing given
  kEmpty,         // no estimate yet: nothing given
};
const char* ToString(HistoryLookup lookup);

class EstimateHistory {
 public:
  void Clear() { size_ = 0; }
  // Appends an estimate (`covariance` may be null: none; `stance_mask` as in
  // TimedEstimate). A stamp not after the newest empties the history first.
  void Push(std::int64_t stamp_ns, const model::BaseState& base, const model::Vector12& q,
            const BaseCovariance* covariance, std::uint8_t stance_mask = 0);
  // The estimate at `stamp_ns` into `out` (untouched for kTooOld and kEmpty); out.stamp_ns
  // is the stamp asked for (kAfterNewest: the newest estimate's).
  // kExtrapolated: p + v dt, R Exp(omega_base dt); joints and covariance the newest's.
  HistoryLookup At(std::int64_t stamp_ns, TimedEstimate& out) const;

  int size() const { return size_; }
  // the oldest and newest stamps kept (size() > 0)
  std::int64_t oldest_stamp_ns() const { return Get(0).stamp_ns; }
  std::int64_t newest_stamp_ns() const { return Get(size_ - 1).stamp_ns; }

 private:
  // the i-th oldest estimate, 0 <= i < size_
  const TimedEstimate& Get(int i) const { return ring_[(head_ + i) % kEstimateHistoryCapacity]; }

  std::array<TimedEstimate, kEstimateHistoryCapacity> ring_{};
  int head_ = 0;  // slot of the oldest estimate
  int size_ = 0;
};

// The estimate between a (weight 1 - s) and b (weight s), s in [0, 1], at stamp_ns.
TimedEstimate Interpolate(const TimedEstimate& a, const TimedEstimate& b, double s, std::int64_t stamp_ns);

}  // namespace stride::estimation
