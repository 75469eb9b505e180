// The state estimator's account in controller_summary.json: which estimator ran, why its
// last estimate failed (the clear reason behind a no_state_estimate latch: imu_stale,
// imu_invalid, diverged, ...), and for the EKF its counters (estimation/kinematic_inertial_ekf.h):
// updates, IMU and stamp faults, divergences (every stance foot's innovation beyond the
// gate for ekf.divergence_time_s), gate rejections, slip re-anchors and touch-downs per
// leg (LF RF LH RH), and the base's standard deviations at the end.
// Not real-time: called once when the summary is written.
#pragma once

#include <nlohmann/json.hpp>

#include "app/control_loop.h"

namespace stride::app {

// Adds the estimator_* keys to `summary`.
void AddEstimatorSummary(const ControlLoop& loop, nlohmann::ordered_json& summary);

}  // namespace stride::app
