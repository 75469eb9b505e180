// Quintic polynomial segment with position, velocity and acceleration given at both
// ends (one scalar axis). Real-time safe, header-only.
#pragma once

#include <algorithm>
#include <array>

namespace stride::swing {

struct ScalarState {
  double p = 0.0;  // position [m]
  double v = 0.0;  // velocity [m/s]
  double a = 0.0;  // acceleration [m/s^2]
};

class Quintic {
 public:
  Quintic() = default;
  // Segment over [t0, t0 + duration] from `start` to `end`. duration > 0.
  Quintic(double t0, double duration, const ScalarState& start, const ScalarState& end) {
    t0_ = t0;
    duration_ = duration;
    const double d = duration, d2 = d * d;
    c_[0] = start.p;
    c_[1] = start.v * d;
    c_[2] = 0.5 * start.a * d2;
    // residuals of the end conditions in the normalised time s = (t - t0) / duration
    const double e0 = end.p - (c_[0] + c_[1] + c_[2]);
    const double e1 = end.v * d - (c_[1] + 2.0 * c_[2]);
    const double e2 = end.a * d2 - 2.0 * c_[2];
    c_[3] = 10.0 * e0 - 4.0 * e1 + 0.5 * e2;
    c_[4] = -15.0 * e0 + 7.0 * e1 - e2;
    c_[5] = 6.0 * e0 - 3.0 * e1 + 0.5 * e2;
  }

  // State at time t, clamped to the segment (outside it: the end state reached by the
  // polynomial, with its boundary velocity and acceleration).
  ScalarState Evaluate(double t) const {
    const double s = std::clamp((t - t0_) / duration_, 0.0, 1.0);
    const auto& c = c_;
    ScalarState out;
    out.p = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
    const double dp = c[1] + s * (2 * c[2] + s * (3 * c[3] + s * (4 * c[4] + s * 5 * c[5])));
    const double ddp = 2 * c[2] + s * (6 * c[3] + s * (12 * c[4] + s * 20 * c[5]));
    out.v = dp / duration_;
    out.a = ddp / (duration_ * duration_);
    return out;
  }

  double t0() const { return t0_; }
  double t_end() const { return t0_ + duration_; }

 private:
  double t0_ = 0.0;
  double duration_ = 1.0;
  std::array<double, 6> c_{};  // coefficients in s
};

}  // namespace stride::swing
