#include "swing/swing_timing.h"

#include <cmath>

namespace stride::swing {

SwingTiming SwingTimingFromGait(const gait::GaitPattern& pattern, int leg) {
  SwingTiming timing;
  const double duty = pattern.duty_factor[leg];
  timing.duration_s = (1.0 - duty) * pattern.stride_duration;
  const double lift = pattern.phase_offset[leg] + duty;
  timing.liftoff_phase = lift - std::floor(lift);
  return timing;
}

double TimeSinceLiftoff(const gait::GaitPattern& pattern, int leg, double stride_phase) {
  if (gait::InStance(pattern, leg, stride_phase)) return -1.0;
  const SwingTiming timing = SwingTimingFromGait(pattern, leg);
  double since = stride_phase - timing.liftoff_phase;
  since -= std::floor(since);
  return since * pattern.stride_duration;
}

}  // namespace stride::swing
