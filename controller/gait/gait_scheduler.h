// Gait scheduler of the locomotion pipeline: a phase clock over a gait pattern
// (gait/gait_pattern.h) with smooth start/stop and gait switching.
//
// Modes:
//   kStand    all four feet in stance, the clock stopped.
//   kWalk     the stride phase s advances by dt / stride_duration; leg i is in stance
//             when the pattern says so. Starting (stand -> walk) begins at s = 0 with
//             every leg that the pattern has in swing there *held* in stance until its
//             touch-down phase (so no leg lifts off mid-way through a swing: the first
//             lift-offs are regular lift-off events of the pattern).
//   kStopping a stop request (walk -> stand), or a gait change reaching the stride
//             boundary (s wraps to 0): legs in stance stay there, swing legs finish their
//             swing and then stay in stance; once all four stand the mode is kStand
//             (and a pending gait starts right away, as above).
// So a gait switch happens at a stride boundary of the old gait, through one brief
// all-stance instant.
//
// The scheduler is a small value type (copyable): the planner copies it and advances
// the copy to predict the contact schedule over its horizon, which is therefore exactly
// what the 400 Hz loop will execute for an unchanged operator request.
// Configure allocates; everything else is real-time safe (no allocation, no throw).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gait/gait_pattern.h"

namespace stride::gait {

enum class GaitMode { kStand, kWalk, kStopping };
const char* ToString(GaitMode mode);

class GaitScheduler {
 public:
  // `gaits` must outlive the scheduler and its copies. Throws std::invalid_argument if
  // it is empty or a pattern is invalid.
  void Configure(const std::vector<gait::GaitPattern>* gaits);
  // Index of the gait named `name`, or -1.
  int FindGait(const std::string& name) const;

  // Operator request: walk with gait index `gait` (ignored when out of range), or stand.
  void SetRequest(bool walk, int gait);
  // Advances the clock by dt [s] (> 0) and updates contacts and events.
  void Advance(double dt);

  GaitMode mode() const { return mode_; }
  int gait_index() const { return gait_; }
  const gait::GaitPattern& gait() const { return (*gaits_)[gait_]; }
  double phase() const { return phase_; }       // stride phase in [0, 1)
  double time() const { return time_; }         // s since Configure (sum of dt)
  bool stance(int leg) const { return stance_[leg]; }
  const std::array<bool, gait::kNumLegs>& stance() const { return stance_; }
  // events of the last Advance
  bool lifted_off(int leg) const { return lifted_off_[leg]; }
  bool touched_down(int leg) const { return touched_down_[leg]; }
  // swing legs: time since lift-off and planned swing duration [s]
  double swing_time(int leg) const { return time_ - liftoff_time_[leg]; }
  double swing_duration(int leg) const { return swing_duration_[leg]; }
  // swing phase alpha in [0, 1] (0 in stance)
  double swing_phase(int leg) const;
  // time until the current swing of the leg touches down according to its pattern
  // (0 for stance legs) [s]
  double time_to_touchdown(int leg) const;

 private:
  void StartGait(int gait);
  bool PatternStance(int leg) const { return gait::InStance(gait(), leg, phase_); }

  const std::vector<gait::GaitPattern>* gaits_ = nullptr;
  GaitMode mode_ = GaitMode::kStand;
  int gait_ = 0;
  int pending_gait_ = -1;  // gait to start when kStand is reached
  bool request_walk_ = false;
  int request_gait_ = 0;
  double phase_ = 0.0;
  double time_ = 0.0;
  std::array<bool, gait::kNumLegs> stance_{true, true, true, true};
  std::array<bool, gait::kNumLegs> held_{};
  std::array<bool, gait::kNumLegs> lifted_off_{};
  std::array<bool, gait::kNumLegs> touched_down_{};
  std::array<double, gait::kNumLegs> liftoff_time_{};
  std::array<double, gait::kNumLegs> swing_duration_{};
};

}  // namespace stride::gait
