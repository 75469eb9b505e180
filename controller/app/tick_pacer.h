// The real-time control loop's clock: slots on an absolute grid of CLOCK_MONOTONIC,
// slot_{k+1} = slot_k + period, each slept to with clock_nanosleep(TIMER_ABSTIME), so
// the loop never drifts however late a wake-up is. A slot that has already passed when
// the loop asks for it is skipped, and so is every slot after it up to the first one
// still in the future: the loop runs once per slot or not at all (no burst of ticks to
// catch up), and the skipped slots are counted as overruns.
//
// Start(first_slot_ns) lays the grid; WaitForNextSlot() advances to the next slot and
// sleeps until it (a signal's EINTR sleeps on), returning the slots it skipped;
// slot_ns() is the slot the loop is in (the wake-up latency is now - slot_ns()).
// Real-time safe: no allocation, no lock, no throw. The clock is injectable (tests).
#pragma once

#include <cstdint>

namespace stride::app {

struct PacerClock {
  std::int64_t (*now_ns)();              // CLOCK_MONOTONIC [ns]
  void (*sleep_until_ns)(std::int64_t);  // returns at or after the absolute time [ns]
};
// clock_gettime / clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC
PacerClock MonotonicPacerClock();

class TickPacer {
 public:
  explicit TickPacer(std::int64_t period_ns, PacerClock clock = MonotonicPacerClock())
      : period_ns_(period_ns), clock_(clock) {}

  void Start(std::int64_t first_slot_ns) {
    slot_ns_ = first_slot_ns;
    started_ = true;
  }
  void Stop() { started_ = false; }
  // after Start: the next slot (skipping those already past), slept to; returns the number skipped
  std::uint64_t WaitForNextSlot();

  bool started() const { return started_; }
  std::int64_t slot_ns() const { return slot_ns_; }
  std::int64_t period_ns() const { return period_ns_; }
  std::uint64_t overruns() const { return overruns_; }  // slots skipped since construction

 private:
  std::int64_t period_ns_;
  PacerClock clock_;
  std::int64_t slot_ns_ = 0;
  bool started_ = false;
  std::uint64_t overruns_ = 0;
};

}  // namespace stride::app
