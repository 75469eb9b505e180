// Per-call timing of the tick benchmarks (bench_estimation, bench_ekf, bench_wbc): the
// thread's CPU clock beside the wall clock, and the median / p99 / max of both reported
// as benchmark counters, so a shared, noisy machine can be read from the CPU columns.
#pragma once

#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <cstddef>
#include <vector>

namespace stride::bench {

// CPU time of the calling thread [us].
inline double ThreadCpuMicros() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

// Sorts both samples [us] (non-empty) and sets the counters median_us, p99_us, max_us,
// cpu_median_us, cpu_p99_us, cpu_max_us.
inline void ReportTickTimes(benchmark::State& state, std::vector<double>& us, std::vector<double>& cpu_us) {
  std::sort(us.begin(), us.end());
  std::sort(cpu_us.begin(), cpu_us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[static_cast<std::size_t>(0.99 * (us.size() - 1))];
  state.counters["max_us"] = us.back();
  state.counters["cpu_median_us"] = cpu_us[cpu_us.size() / 2];
  state.counters["cpu_p99_us"] = cpu_us[static_cast<std::size_t>(0.99 * (cpu_us.size() - 1))];
  state.counters["cpu_max_us"] = cpu_us.back();
}

}  // namespace stride::bench
