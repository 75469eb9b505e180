#include "sim/sensors/encoder_model.h"

#include <cmath>
#include <stdexcept>

namespace stride::sim::sensors {

void EncoderModel::Configure(const scenario::EncoderOptions& options, std::uint64_t seed) {
  if (options.bits < 1 || options.bits > 52) throw std::invalid_argument("encoder model: bits must be in [1, 52]");
  if (!(options.position_noise_rad >= 0.0) || !(options.velocity_noise_radps >= 0.0)) {
    throw std::invalid_argument("encoder model: noise must be >= 0");
  }
  for (double offset : options.calibration_offset_rad) {
    if (!std::isfinite(offset)) throw std::invalid_argument("encoder model: calibration offsets must be finite");
  }
  o_ = options;
  seed_ = seed;
  step_ = 2.0 * M_PI / std::ldexp(1.0, options.bits);
  Reset();
}

void EncoderModel::Reset() { rng_.Seed(seed_, kStreamEncoders); }

void EncoderModel::Measure(const hal::JointVector& q_true, const hal::JointVector& qd_true, hal::JointVector& q_meas,
                           hal::JointVector& qd_meas) {
  for (int j = 0; j < hal::kNumJoints; ++j) {
    const double q = q_true[j] + o_.calibration_offset_rad[j % 3] + o_.position_noise_rad * rng_.Normal();
    q_meas[j] = step_ * std::nearbyint(q / step_);
    qd_meas[j] = qd_true[j] + o_.velocity_noise_radps * rng_.Normal();
  }
}

}  // namespace stride::sim::sensors
