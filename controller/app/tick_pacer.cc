#include "app/tick_pacer.h"

#include <time.h>

#include <cerrno>

namespace stride::app {
namespace {

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void SleepUntilNs(std::int64_t deadline_ns) {
  const timespec deadline{static_cast<time_t>(deadline_ns / 1000000000), static_cast<long>(deadline_ns % 1000000000)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
  }
}

}  // namespace

PacerClock MonotonicPacerClock() { return {&MonotonicNs, &SleepUntilNs}; }

std::uint64_t TickPacer::WaitForNextSlot() {
  slot_ns_ += period_ns_;
  std::uint64_t skipped = 0;
  if (const std::int64_t now = clock_.now_ns(); now > slot_ns_) {
    // the first slot after now: the ones in between are lost, not made up
    skipped = static_cast<std::uint64_t>((now - slot_ns_) / period_ns_) + 1;
    slot_ns_ += static_cast<std::int64_t>(skipped) * period_ns_;
    overruns_ += skipped;
  }
  clock_.sleep_until_ns(slot_ns_);
  return skipped;
}

}  // namespace stride::app
