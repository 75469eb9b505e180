// Swing timing of a leg from its gait pattern (gait_pattern.h conventions: leg i is in
// stance for stride phase s in [phase_offset_i, phase_offset_i + duty_factor_i) mod 1).
// Real-time safe (no allocation).
#pragma once

#include "gait/gait_pattern.h"

namespace stride::swing {

struct SwingTiming {
  double duration_s = 0.0;     // (1 - duty_factor) * stride_duration [s]
  double liftoff_phase = 0.0;  // stride phase of lift-off in [0, 1) [-]
};
SwingTiming SwingTimingFromGait(const gait::GaitPattern& pattern, int leg);

// Time since lift-off [s] at stride phase `stride_phase` (any real, taken mod 1), or a
// negative value when the leg is in stance there.
double TimeSinceLiftoff(const gait::GaitPattern& pattern, int leg, double stride_phase);

}  // namespace stride::swing
