#include "swing/swing_timing.h"

#include <gtest/gtest.h>

namespace stride::swing {
namespace {

TEST(SwingTiming, FromTrotPattern) {
  gait::GaitPattern trot;
  trot.stride_duration = 0.8;
  trot.phase_offset = {0.0, 0.5, 0.5, 0.0};
  trot.duty_factor = {0.6, 0.6, 0.6, 0.6};
  const SwingTiming lf = SwingTimingFromGait(trot, 0);
  EXPECT_NEAR(lf.duration_s, 0.32, 1e-12);  // 0.4 * 0.8
  EXPECT_NEAR(lf.liftoff_phase, 0.6, 1e-12);
  const SwingTiming rf = SwingTimingFromGait(trot, 1);
  EXPECT_NEAR(rf.liftoff_phase, 0.1, 1e-12);  // 0.5 + 0.6 wraps
  EXPECT_NEAR(TimeSinceLiftoff(trot, 0, 0.7), 0.08, 1e-12);
  EXPECT_NEAR(TimeSinceLiftoff(trot, 1, 0.2), 0.08, 1e-12);
  EXPECT_NEAR(TimeSinceLiftoff(trot, 1, 1.2), 0.08, 1e-12);
  EXPECT_LT(TimeSinceLiftoff(trot, 0, 0.3), 0.0);  // stance
}

}  // namespace
}  // namespace stride::swing
