// TickPacer: the slots stay on the absolute grid however late the wake-ups are, a slot
// already past is skipped (not made up) and counted; with the real clock no wake-up comes
// before its slot.
#include "app/tick_pacer.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace stride::app {
namespace {

// a fake monotonic clock: sleeping jumps to the deadline plus the next wake-up latency
std::int64_t g_now_ns = 0;
std::int64_t g_wake_latency_ns = 0;
std::vector<std::int64_t> g_sleeps;
std::int64_t FakeNow() { return g_now_ns; }
void FakeSleepUntil(std::int64_t deadline_ns) {
  g_sleeps.push_back(deadline_ns);
  if (deadline_ns > g_now_ns) g_now_ns = deadline_ns;
  g_now_ns += g_wake_latency_ns;
}

class TickPacerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    g_now_ns = 0;
    g_wake_latency_ns = 0;
    g_sleeps.clear();
  }
  static constexpr std::int64_t kPeriod = 2500000;
  TickPacer pacer_{kPeriod, PacerClock{&FakeNow, &FakeSleepUntil}};
};

TEST_F(TickPacerTest, SlotsStayOnTheGridHoweverLateTheWakeUps) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::int64_t> latency(0, 900000), work(50000, 1200000);
  const std::int64_t first = 1234567;
  g_now_ns = first;
  pacer_.Start(first);
  for (int k = 1; k <= 2000; ++k) {
    g_wake_latency_ns = latency(rng);
    ASSERT_EQ(pacer_.WaitForNextSlot(), 0u) << "slot " << k;
    // next = previous + period: the grid of the first slot, never of the last wake-up
    ASSERT_EQ(pacer_.slot_ns(), first + k * kPeriod);
    ASSERT_EQ(g_sleeps.back(), first + k * kPeriod);
    ASSERT_GE(g_now_ns, pacer_.slot_ns());
    g_now_ns += work(rng);  // the tick, shorter than what is left of the period
  }
  EXPECT_EQ(pacer_.overruns(), 0u);
}

TEST_F(TickPacerTest, PassedSlotsAreSkippedAndCounted) {
  pacer_.Start(0);
  // the tick ran 2.7 periods: the slots at 1 and 2 periods have passed
  g_now_ns = 2 * kPeriod + 7 * kPeriod / 10;
  EXPECT_EQ(pacer_.WaitForNextSlot(), 2u);
  EXPECT_EQ(pacer_.slot_ns(), 3 * kPeriod);
  EXPECT_EQ(g_sleeps.back(), 3 * kPeriod) << "the first slot still in the future, on the grid";
  EXPECT_EQ(pacer_.overruns(), 2u);
  // ready exactly at the slot: it has not passed
  g_now_ns = 4 * kPeriod;
  EXPECT_EQ(pacer_.WaitForNextSlot(), 0u);
  EXPECT_EQ(pacer_.slot_ns(), 4 * kPeriod);
  // one nanosecond after it: lost
  g_now_ns = 5 * kPeriod + 1;
  EXPECT_EQ(pacer_.WaitForNextSlot(), 1u);
  EXPECT_EQ(pacer_.slot_ns(), 6 * kPeriod);
  EXPECT_EQ(pacer_.overruns(), 3u);
  // and the loop goes on at one tick per slot, no burst
  EXPECT_EQ(pacer_.WaitForNextSlot(), 0u);
  EXPECT_EQ(pacer_.slot_ns(), 7 * kPeriod);
}

TEST_F(TickPacerTest, StartLaysANewGrid) {
  pacer_.Start(100);
  pacer_.WaitForNextSlot();
  EXPECT_EQ(pacer_.slot_ns(), 100 + kPeriod);
  pacer_.Stop();
  EXPECT_FALSE(pacer_.started());
  pacer_.Start(5 * kPeriod + 3);
  EXPECT_TRUE(pacer_.started());
  pacer_.WaitForNextSlot();
  EXPECT_EQ(pacer_.slot_ns(), 6 * kPeriod + 3);
}

TEST(TickPacer, TheMonotonicClockNeverWakesBeforeTheSlot) {
  const PacerClock clock = MonotonicPacerClock();
  TickPacer pacer(1000000);
  pacer.Start(clock.now_ns());
  for (int k = 0; k < 20; ++k) {
    pacer.WaitForNextSlot();
    EXPECT_GE(clock.now_ns(), pacer.slot_ns());
  }
}

}  // namespace
}  // namespace stride::app
