// GaitScheduler: phase clock, smooth start/stop, gait switching at stride boundaries.
#include "gait/gait_scheduler.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include "test_support/test_paths.h"

namespace stride::gait {
namespace {

constexpr double kDt = 0.0025;

class GaitSchedulerTest : public ::testing::Test {
 protected:
  GaitSchedulerTest() {
    gaits_.push_back(gait::LoadGaitPattern(testing::SourcePath("config/gaits/trot.yaml")));
    gaits_.push_back(gait::LoadGaitPattern(testing::SourcePath("config/gaits/flying_trot.yaml")));
    s_.Configure(&gaits_);
  }
  int Steps(double seconds) const { return static_cast<int>(std::lround(seconds / kDt)); }
  bool AllStance() const { return s_.stance(0) && s_.stance(1) && s_.stance(2) && s_.stance(3); }

  std::vector<gait::GaitPattern> gaits_;
  GaitScheduler s_;
};

TEST_F(GaitSchedulerTest, StandsWithTheClockStopped) {
  for (int k = 0; k < 400; ++k) s_.Advance(kDt);
  EXPECT_EQ(s_.mode(), GaitMode::kStand);
  EXPECT_TRUE(AllStance());
  EXPECT_EQ(s_.phase(), 0.0);
  EXPECT_NEAR(s_.time(), 1.0, 1e-9);
}

TEST_F(GaitSchedulerTest, StartLiftsOffOnlyAtPatternLiftoffs) {
  // trot: LF/RH stance [0.4, 1.0), RF/LH [0.9, 1.5): from s = 0, LF and RH are held in
  // stance until 0.4 and the first lift-off is RF + LH at s = 0.5 (0.45 s)
  s_.SetRequest(true, 0);
  int first_liftoff_step = -1;
  for (int k = 1; k <= Steps(0.9); ++k) {
    s_.Advance(kDt);
    for (int leg = 0; leg < 4; ++leg) {
      if (s_.lifted_off(leg) && first_liftoff_step < 0) {
        first_liftoff_step = k;
        EXPECT_TRUE(leg == 1 || leg == 2) << "leg " << leg;
      }
    }
    if (k < Steps(0.45)) EXPECT_TRUE(AllStance()) << "step " << k;
  }
  EXPECT_EQ(s_.mode(), GaitMode::kWalk);
  EXPECT_NEAR(first_liftoff_step * kDt, 0.45, 2 * kDt);
}

TEST_F(GaitSchedulerTest, SteadyWalkFollowsThePatternAndSwingTiming) {
  s_.SetRequest(true, 0);
  for (int k = 0; k < Steps(1.0); ++k) s_.Advance(kDt);
  for (int k = 0; k < Steps(2.0); ++k) {
    s_.Advance(kDt);
    for (int leg = 0; leg < 4; ++leg) {
      EXPECT_EQ(s_.stance(leg), gait::InStance(gaits_[0], leg, s_.phase())) << "leg " << leg;
      if (s_.lifted_off(leg)) EXPECT_NEAR(s_.swing_duration(leg), 0.4 * 0.9, 2 * kDt);
      if (!s_.stance(leg)) {
        EXPECT_GE(s_.swing_phase(leg), 0.0);
        EXPECT_LE(s_.swing_phase(leg), 1.0);
      }
    }
  }
}

TEST_F(GaitSchedulerTest, StopFinishesSwingsWithoutNewLiftoffs) {
  s_.SetRequest(true, 0);
  for (int k = 0; k < Steps(1.5); ++k) s_.Advance(kDt);  // s = 0.67: RF, LH in swing
  ASSERT_FALSE(s_.stance(1));
  ASSERT_FALSE(s_.stance(2));
  s_.SetRequest(false, 0);
  int steps_to_stand = 0;
  while (s_.mode() != GaitMode::kStand && steps_to_stand < Steps(1.0)) {
    s_.Advance(kDt);
    for (int leg = 0; leg < 4; ++leg) EXPECT_FALSE(s_.lifted_off(leg));
    ++steps_to_stand;
  }
  EXPECT_EQ(s_.mode(), GaitMode::kStand);
  EXPECT_TRUE(AllStance());
  EXPECT_LE(steps_to_stand * kDt, 0.4 * 0.9 + 2 * kDt);  // at most one swing duration
  for (int k = 0; k < 100; ++k) s_.Advance(kDt);
  EXPECT_TRUE(AllStance());
}

TEST_F(GaitSchedulerTest, GaitSwitchWaitsForTheStrideBoundary) {
  s_.SetRequest(true, 0);
  for (int k = 0; k < Steps(0.5); ++k) s_.Advance(kDt);
  s_.SetRequest(true, 1);
  const double phase_at_request = s_.phase();
  bool switched = false;
  double phase_when_left_walk = -1.0;
  for (int k = 0; k < Steps(3.0) && !switched; ++k) {
    const double before = s_.phase();
    s_.Advance(kDt);
    if (s_.mode() != GaitMode::kWalk && phase_when_left_walk < 0.0) phase_when_left_walk = before;
    if (s_.gait_index() == 1) switched = true;
    if (!switched) EXPECT_EQ(s_.gait_index(), 0);
  }
  // the old gait ran to the end of its stride (the phase wrapped), not stopped early
  EXPECT_GT(phase_when_left_walk, phase_at_request);
  EXPECT_GT(phase_when_left_walk, 1.0 - 2 * kDt / 0.9);
  EXPECT_LT(s_.phase(), 0.05) << "the new gait starts at phase 0";
  EXPECT_TRUE(switched);
  EXPECT_EQ(s_.mode(), GaitMode::kWalk);
}

TEST_F(GaitSchedulerTest, CopiesPredictTheOriginal) {
  s_.SetRequest(true, 0);
  for (int k = 0; k < 333; ++k) s_.Advance(kDt);
  GaitScheduler copy = s_;
  for (int k = 0; k < 500; ++k) {
    s_.Advance(kDt);
    copy.Advance(kDt);
    ASSERT_EQ(copy.stance(), s_.stance());
    ASSERT_EQ(copy.phase(), s_.phase());
  }
}

// FNV-1a over the bit patterns of everything the scheduler reports, per tick
class TraceHash {
 public:
  void Add(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof(bits));
    Add(bits);
  }
  void Add(std::uint64_t v) {
    for (int b = 0; b < 8; ++b) {
      hash_ ^= (v >> (8 * b)) & 0xffu;
      hash_ *= 1099511628211ull;
    }
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 14695981039346656037ull;
};

void HashTick(const GaitScheduler& s, TraceHash& h) {
  h.Add(static_cast<std::uint64_t>(s.mode()));
  h.Add(static_cast<std::uint64_t>(s.gait_index()));
  h.Add(s.phase());
  h.Add(s.time());
  for (int leg = 0; leg < 4; ++leg) {
    h.Add(static_cast<std::uint64_t>(s.stance(leg) | s.lifted_off(leg) << 1 | s.touched_down(leg) << 2));
    h.Add(s.swing_time(leg));
    h.Add(s.swing_duration(leg));
    h.Add(s.swing_phase(leg));
    h.Add(s.time_to_touchdown(leg));
  }
}

// Without contact input the schedule is bit-for-bit the one of the scheduler before
// contact events existed (hash recorded from that implementation, commit c75a440):
// start, steady trot, switch to the flying trot, stop, restart, odd time steps.
TEST_F(GaitSchedulerTest, WithoutContactInputTheScheduleIsUnchangedBitForBit) {
  TraceHash h;
  auto run = [&](double seconds, double dt) {
    for (int k = 0; k < static_cast<int>(std::lround(seconds / dt)); ++k) {
      s_.Advance(dt);
      HashTick(s_, h);
    }
  };
  run(0.3, kDt);
  s_.SetRequest(true, 0);
  run(2.0, kDt);
  s_.SetRequest(true, 1);
  run(2.0, kDt);
  s_.SetRequest(false, 1);
  run(1.0, kDt);
  s_.SetRequest(true, 0);
  run(1.3, 0.0031);
  s_.SetRequest(true, 7);  // out of range: ignored
  run(0.7, 0.002);
  s_.SetRequest(false, 0);
  run(1.0, kDt);
  EXPECT_EQ(h.value(), 1880864103298148374ull) << "trace hash " << h.value();
}

// --- contact events ---------------------------------------------------------------

class ContactEventTest : public GaitSchedulerTest {
 protected:
  // walking trot at the start of LF's swing (LF: stance [0.4, 1.0) of the stride)
  void WalkToLfLiftoff() {
    s_.SetRequest(true, 0);
    ref_ = s_;
    for (int k = 0; k < Steps(3.0); ++k) {
      Both();
      if (s_.lifted_off(0)) return;
    }
    FAIL() << "LF never lifted off";
  }
  // one tick: the reference blind, the scheduler under test with a perfect contact
  // estimate (the reference's stance of this tick), LF's replaced by `lf_contact`
  void Both(std::optional<bool> lf_contact = std::nullopt) {
    ref_.Advance(kDt);
    std::array<bool, 4> contact = ref_.stance();
    if (lf_contact) contact[0] = *lf_contact;
    s_.Advance(kDt, contact);
  }
  // From here on, with a perfect contact estimate of its own schedule, the scheduler
  // under test follows the blind reference `held` ticks behind.
  void ExpectBlindScheduleShiftedBy(int held) {
    GaitScheduler own = s_;  // its own schedule, blind
    std::vector<std::array<bool, 4>> ref_stances;
    for (int k = 0; k < Steps(2.0); ++k) {
      ref_.Advance(kDt);
      own.Advance(kDt);
      s_.Advance(kDt, own.stance());
      ref_stances.push_back(ref_.stance());
      ASSERT_EQ(s_.stance(), own.stance()) << "tick " << k;
      if (k >= held) ASSERT_EQ(s_.stance(), ref_stances[k - held]) << "tick " << k;
    }
  }
  GaitScheduler ref_;  // blind reference
};

TEST_F(ContactEventTest, PerfectContactsGiveTheBlindSchedule) {
  s_.SetRequest(true, 0);
  ref_ = s_;
  for (int k = 0; k < Steps(4.0); ++k) {
    if (k == Steps(2.0)) {
      s_.SetRequest(false, 0);
      ref_.SetRequest(false, 0);
    }
    Both();
    ASSERT_EQ(s_.stance(), ref_.stance()) << "tick " << k;
    ASSERT_EQ(s_.phase(), ref_.phase());
    ASSERT_EQ(s_.mode(), ref_.mode());
  }
  EXPECT_EQ(s_.early_touchdowns() + s_.late_touchdowns() + s_.missed_touchdowns(), 0);
}

TEST_F(ContactEventTest, EarlyTouchdownStartsStanceAndKeepsTheLiftoffTime) {
  WalkToLfLiftoff();
  // swing 0.36 s: a contact at 30 % is ignored (the foot just left), at 70 % it lands
  int ticks = 0;
  while (s_.swing_phase(0) < 0.7) {
    Both(s_.swing_phase(0) > 0.25 && s_.swing_phase(0) < 0.35);  // ignored
    ASSERT_FALSE(s_.stance(0)) << "tick " << ticks;
    ++ticks;
  }
  EXPECT_EQ(s_.early_touchdowns(), 0);
  Both(true);
  EXPECT_TRUE(s_.stance(0));
  EXPECT_TRUE(s_.touched_down(0));
  EXPECT_FALSE(ref_.stance(0));
  EXPECT_EQ(s_.early_touchdowns(), 1);
  // held in stance (even if the estimate flickers) until the pattern's stance, then the
  // lift-off at exactly the blind schedule's tick; the other legs are untouched
  bool lifted_together = false;
  for (int k = 0; k < Steps(1.0); ++k) {
    Both(k % 3 != 0);
    for (int leg = 1; leg < 4; ++leg) ASSERT_EQ(s_.stance(leg), ref_.stance(leg));
    if (ref_.lifted_off(0)) {
      EXPECT_TRUE(s_.lifted_off(0));
      lifted_together = true;
      break;
    }
    ASSERT_TRUE(s_.stance(0)) << "tick " << k;
  }
  EXPECT_TRUE(lifted_together);
  EXPECT_EQ(s_.phase(), ref_.phase());
  EXPECT_EQ(s_.swing_duration(0), ref_.swing_duration(0));
}

// the momentum observer can read "contact" on a foot that has just left the ground and
// keep reading it (hysteresis): a contact without a break since lift-off is no touch-down
TEST_F(ContactEventTest, AContactUnbrokenSinceLiftoffDoesNotEndTheSwing) {
  WalkToLfLiftoff();
  int ticks = 0;
  while (!ref_.touched_down(0)) {
    Both(true);
    if (!ref_.stance(0)) ASSERT_FALSE(s_.stance(0)) << "tick " << ticks;
    ++ticks;
  }
  EXPECT_TRUE(s_.stance(0));  // at the planned touch-down, with contact: on time
  EXPECT_EQ(s_.early_touchdowns() + s_.late_touchdowns() + s_.missed_touchdowns(), 0);
  // one tick without contact in the next swing, then contact: that one is a touch-down
  while (!ref_.lifted_off(0)) Both();
  Both(false);
  while (!s_.stance(0) && !ref_.stance(0)) Both(true);
  EXPECT_TRUE(s_.stance(0));
  EXPECT_FALSE(ref_.stance(0));
  EXPECT_EQ(s_.early_touchdowns(), 1);
}

TEST_F(ContactEventTest, LateTouchdownExtendsTheSwingUntilContact) {
  WalkToLfLiftoff();
  // no contact for LF past its planned touch-down
  while (!ref_.touched_down(0)) {
    Both(false);
  }
  EXPECT_FALSE(s_.stance(0));
  EXPECT_TRUE(s_.in_extension(0));
  EXPECT_EQ(s_.time_in_extension(0), 0.0);
  EXPECT_EQ(s_.swing_phase(0), 1.0);
  EXPECT_EQ(s_.time_to_touchdown(0), 0.0);
  for (int k = 0; k < 16; ++k) {  // 40 ms
    Both(false);
    ASSERT_TRUE(s_.in_extension(0));
  }
  EXPECT_NEAR(s_.time_in_extension(0), 16 * kDt, 1e-9);
  EXPECT_GT(s_.swing_time(0), s_.swing_duration(0));
  Both(true);  // contact now
  EXPECT_TRUE(s_.stance(0));
  EXPECT_TRUE(s_.touched_down(0));
  EXPECT_FALSE(s_.in_extension(0));
  EXPECT_EQ(s_.time_in_extension(0), 0.0);
  EXPECT_EQ(s_.late_touchdowns(), 1);
  EXPECT_EQ(s_.missed_touchdowns(), 0);
  // LF landed before the other pair's lift-off was due: the clock was not held
  EXPECT_EQ(s_.touchdown_counters().clock_held_s, 0.0);
  // the stance is shorter: lift-off still at the pattern's time
  for (int k = 0; k < Steps(1.0) && !ref_.lifted_off(0); ++k) {
    Both();
    ASSERT_EQ(s_.stance(), ref_.stance());
  }
  EXPECT_TRUE(s_.lifted_off(0));
}

TEST_F(ContactEventTest, NoOtherLegLiftsOffWhileALegExtends) {
  WalkToLfLiftoff();
  while (!ref_.touched_down(0)) Both(false);
  // RF and LH are due to lift off 0.09 s after the planned touch-down: the blind
  // reference lifts them, the scheduler holds its clock there while LF extends
  bool ref_lifted = false;
  int ticks_to_hold = -1;
  for (int k = 0; k < Steps(0.2); ++k) {
    const double phase = s_.phase();
    Both(false);
    ref_lifted = ref_lifted || ref_.lifted_off(1);
    ASSERT_TRUE(s_.in_extension(0));
    for (int leg = 1; leg < 4; ++leg) ASSERT_TRUE(s_.stance(leg)) << "leg " << leg << " tick " << k;
    if (ticks_to_hold < 0 && s_.phase() == phase) ticks_to_hold = k;
    if (ticks_to_hold >= 0) ASSERT_EQ(s_.phase(), phase) << "tick " << k;
  }
  EXPECT_TRUE(ref_lifted);
  EXPECT_NEAR(ticks_to_hold * kDt, 0.1 * 0.9, 1.5 * kDt);
  EXPECT_NEAR(s_.touchdown_counters().clock_held_s, 0.2 - ticks_to_hold * kDt, 1.5 * kDt);
  Both(true);
  EXPECT_TRUE(s_.stance(0));
  EXPECT_EQ(s_.late_touchdowns(), 1);
  // the clock runs again and the lift-off that waited comes at once
  Both(true);
  EXPECT_TRUE(s_.lifted_off(1));
  EXPECT_TRUE(s_.lifted_off(2));
  // from here on: the blind schedule, later by the time held
  ExpectBlindScheduleShiftedBy(static_cast<int>(std::lround(s_.touchdown_counters().clock_held_s / kDt)));
}

TEST_F(ContactEventTest, WithoutTheHoldTheOtherPairLiftsOffWhileLfExtends) {
  gait::TouchdownConfig config;
  config.hold_clock_while_extending = false;
  s_.Configure(&gaits_, config);
  WalkToLfLiftoff();
  while (!ref_.touched_down(0)) Both(false);
  for (int k = 0; k < Steps(0.2) && !ref_.lifted_off(1); ++k) Both(false);
  EXPECT_TRUE(s_.in_extension(0));
  EXPECT_TRUE(s_.lifted_off(1));  // at the pattern's time: LF in the air, RH alone stands
  EXPECT_TRUE(s_.lifted_off(2));
  EXPECT_EQ(s_.phase(), ref_.phase());
  EXPECT_EQ(s_.touchdown_counters().clock_held_s, 0.0);
}

TEST_F(ContactEventTest, AGaitWithoutTouchdownEventsKeepsTheBlindSchedule) {
  gaits_[0].touchdown_events = false;
  WalkToLfLiftoff();
  // a contact late in the swing and none at the planned touch-down: both ignored
  for (int k = 0; k < Steps(1.0); ++k) {
    Both(s_.swing_phase(0) > 0.7 && s_.swing_phase(0) < 0.9 ? std::optional<bool>(true) : std::optional<bool>(false));
    ASSERT_EQ(s_.stance(), ref_.stance()) << "tick " << k;
    ASSERT_FALSE(s_.in_extension(0));
  }
  EXPECT_EQ(s_.early_touchdowns() + s_.late_touchdowns() + s_.missed_touchdowns(), 0);
}

TEST_F(ContactEventTest, ContactWithinTheOnTimeWindowIsNotLate) {
  WalkToLfLiftoff();
  while (!ref_.touched_down(0)) Both(false);
  ASSERT_TRUE(s_.in_extension(0));
  for (int k = 0; k < 4; ++k) Both(false);  // 10 ms of estimate lag, inside the 30 ms window
  Both(true);
  EXPECT_TRUE(s_.stance(0));
  EXPECT_TRUE(s_.touched_down(0));
  EXPECT_EQ(s_.late_touchdowns() + s_.missed_touchdowns() + s_.early_touchdowns(), 0);
  gait::TouchdownConfig bad;
  bad.on_time_window_s = bad.max_extension_s + 0.01;
  EXPECT_THROW(s_.Configure(&gaits_, bad), std::invalid_argument);
}

TEST_F(ContactEventTest, MissedTouchdownEndsTheExtensionAtItsLimit) {
  gait::TouchdownConfig config;
  config.max_extension_s = 0.05;
  config.on_time_window_s = 0.02;
  s_.Configure(&gaits_, config);
  WalkToLfLiftoff();
  int extension_ticks = 0;
  for (int k = 0; k < Steps(1.0); ++k) {
    Both(false);  // never
    if (s_.in_extension(0)) ++extension_ticks;
    if (ref_.stance(0) && s_.stance(0)) break;
  }
  EXPECT_TRUE(s_.stance(0));
  EXPECT_TRUE(s_.touched_down(0));
  EXPECT_EQ(s_.missed_touchdowns(), 1);
  EXPECT_EQ(s_.late_touchdowns(), 0);
  EXPECT_NEAR(extension_ticks * kDt, 0.05, 1.5 * kDt);
  // no contact input for a stance leg changes nothing: it stands until its lift-off
  for (int k = 0; k < Steps(1.0) && !ref_.lifted_off(0); ++k) {
    Both(false);
    ASSERT_EQ(s_.stance(), ref_.stance());
  }
}

// the planner copies the scheduler and advances the copy blind: a leg in extension
// touches down at once and the copy then follows the nominal schedule
TEST_F(ContactEventTest, BlindCopyOfAnExtendingSchedulerPredictsTheNominalSchedule) {
  WalkToLfLiftoff();
  while (!s_.in_extension(0)) {
    Both(false);
  }
  for (int k = 0; k < 4; ++k) {
    Both(false);
  }
  GaitScheduler copy = s_;
  copy.Advance(kDt);
  ref_.Advance(kDt);
  EXPECT_TRUE(copy.stance(0));
  EXPECT_TRUE(copy.touched_down(0));
  EXPECT_FALSE(copy.in_extension(0));
  EXPECT_EQ(copy.missed_touchdowns() + copy.late_touchdowns(), 0);
  for (int k = 0; k < Steps(2.0); ++k) {
    copy.Advance(kDt);
    ref_.Advance(kDt);
    ASSERT_EQ(copy.stance(), ref_.stance()) << "tick " << k;
    ASSERT_EQ(copy.phase(), ref_.phase());
  }
}

// a stop request while a leg extends: the robot stands only once it has touched down
TEST_F(ContactEventTest, StoppingWaitsForTheExtendingLeg) {
  WalkToLfLiftoff();
  s_.SetRequest(false, 0);
  ref_.SetRequest(false, 0);
  int k = 0;
  for (; k < Steps(1.0) && ref_.mode() != GaitMode::kStand; ++k) {
    Both(false);
  }
  ASSERT_EQ(ref_.mode(), GaitMode::kStand);
  EXPECT_EQ(s_.mode(), GaitMode::kStopping);
  EXPECT_TRUE(s_.in_extension(0));
  for (int j = 0; j < 16; ++j) s_.Advance(kDt, {false, true, true, true});  // 40 ms: late
  EXPECT_EQ(s_.mode(), GaitMode::kStopping);
  s_.Advance(kDt, {true, true, true, true});
  EXPECT_EQ(s_.mode(), GaitMode::kStand);
  EXPECT_EQ(s_.late_touchdowns(), 1);
}

TEST(TouchdownConfig, ValidateAndConfigure) {
  gait::TouchdownConfig c;
  EXPECT_NO_THROW(gait::Validate(c));
  c.early_min_swing_phase = 1.2;
  EXPECT_THROW(gait::Validate(c), std::invalid_argument);
  c = gait::TouchdownConfig{};
  c.max_extension_s = -0.1;
  EXPECT_THROW(gait::Validate(c), std::invalid_argument);
  std::vector<gait::GaitPattern> gaits = {gait::LoadGaitPattern(testing::SourcePath("config/gaits/trot.yaml"))};
  GaitScheduler s;
  EXPECT_THROW(s.Configure(&gaits, c), std::invalid_argument);
  c.max_extension_s = 0.07;
  c.on_time_window_s = 0.03;
  s.Configure(&gaits, c);
  EXPECT_EQ(s.touchdown_config().max_extension_s, 0.07);
}

}  // namespace
}  // namespace stride::gait
