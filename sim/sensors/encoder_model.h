// Joint encoders (all 12 joints, HAL order): an absolute position encoder with
// `bits` of resolution and white noise, and a velocity reading with white noise:
//   q_meas  = step * round((q_true + c + sigma_q n) / step),  step = 2 pi / 2^bits   [rad]
//             c: the joint kind's calibration offset (calibration_offset_rad, HAA HFE KFE)
//   qd_meas = qd_true + sigma_qd n                                               [rad/s]
// n ~ N(0, 1) fresh per joint and sample. Numbers: scenarios/parser/sensor_options.h.
// Lifecycle: Configure (may throw std::invalid_argument) -> Reset -> Measure per sample;
// Measure does not allocate, lock or throw.
#pragma once

#include <cstdint>

#include "hal/robot_types.h"
#include "scenarios/parser/sensor_options.h"
#include "sim/sensors/random_stream.h"

namespace stride::sim::sensors {

class EncoderModel {
 public:
  void Configure(const scenario::EncoderOptions& options, std::uint64_t seed);
  void Reset();
  void Measure(const hal::JointVector& q_true, const hal::JointVector& qd_true, hal::JointVector& q_meas,
               hal::JointVector& qd_meas);
  double step_rad() const { return step_; }

 private:
  scenario::EncoderOptions o_;
  std::uint64_t seed_ = 0;
  double step_ = 0.0;
  RandomStream rng_;
};

}  // namespace stride::sim::sensors
