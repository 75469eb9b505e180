// Synthetic motion-optimizer inputs for tests and benchmarks (the locomotion issue feeds
// real footholds later): the robot walks at a constant plane-frame velocity and yaw rate;
// each stance period of a leg gets one foothold, placed at the nominal stance offset
// around the CoM at the middle of that stance period, on flat ground (z = ground_height)
// optionally perturbed per foothold by a seeded uniform height noise.
// Not real-time safe (allocates).
#pragma once

#include <array>
#include <cstdint>

#include "gait/gait_pattern.h"
#include "motion/motion_problem.h"

namespace stride::motion {

struct SyntheticOptions {
  Eigen::Vector2d velocity{0.3, 0.0};  // [m/s] plane frame
  double yaw_rate = 0.0;               // [rad/s]
  double height = 0.50;                // [m] regularizer CoM height above the ground
  double ground_height = 0.0;          // [m]
  double foothold_height_noise = 0.0;  // [m] +- uniform per foothold
  std::array<Eigen::Vector2d, 4> nominal_foot{
      {{0.36, 0.20}, {0.36, -0.20}, {-0.36, 0.20}, {-0.36, -0.20}}};  // [m] base frame xy
  Vector6d initial_offset = Vector6d::Zero();                         // added to zeta_init (regularizer at t = 0)
  uint32_t seed = 1;
};

MotionInputs MakeSyntheticInputs(const gait::ContactSchedule& schedule, const SyntheticOptions& options);

// Receding horizon: the robot has followed `previous` for dt [s]. The initial state
// becomes the previous plan's state at dt, the regularizer and the footholds are moved
// by the xy the CoM travelled relative to the synthetic start, and `previous` is set as
// the previous solution (eq 4.10) with offset dt. `in` must come from
// MakeSyntheticInputs for the shifted schedule.
void ShiftForReplan(const MotionPlan& previous, double dt, MotionInputs* in);

}  // namespace stride::motion
