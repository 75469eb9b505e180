// A fixed-size histogram of durations in microseconds with log-spaced bins, for
// statistics gathered in the real-time path (tick period, wake-up latency): Add() is
// O(1), allocates nothing, takes no lock and never throws; the summary is read from the
// bins, so no sample is stored.
//
// Bins: bin 0 holds [0, 1 us) (and anything not >= 0, e.g. NaN); bin i in 1 ..
// kDecades * k holds [10^((i-1)/k), 10^(i/k)) us with k = kBinsPerDecade, up to
// kMaxUs = 10 s; the last bin holds [10 s, inf). A bin is 1.16 % of its value wide
// (29 us at 2.5 ms, 0.6 us at 50 us).
//
// Quantile(q) is the k-th smallest sample, k = max(1, ceil(q * count)), read as the
// upper edge of the bin that holds it and clamped to [min, max] of the samples: it is at
// most one bin width above that sample and never below it (exact when all samples of
// that bin are the min or the max); a sample beyond 10 s reads as the max. count, min and
// max are exact.
#pragma once

#include <array>
#include <cstdint>

namespace stride::common {

struct DurationSummary {
  std::uint64_t count = 0;
  double median_us = 0.0, p99_us = 0.0, max_us = 0.0;  // 0 when count is 0
};

class DurationHistogram {
 public:
  static constexpr int kDecades = 7;          // 1 us .. 10 s
  static constexpr int kBinsPerDecade = 200;  // bin width 10^(1/200) - 1 = 1.16 %
  static constexpr int kBins = 2 + kDecades * kBinsPerDecade;
  static constexpr double kMaxUs = 1e7;

  void Add(double us);
  void Clear() { *this = DurationHistogram{}; }

  std::uint64_t count() const { return count_; }
  double min_us() const { return count_ == 0 ? 0.0 : min_us_; }
  double max_us() const { return count_ == 0 ? 0.0 : max_us_; }
  // q in [0, 1]; 0 when empty
  double Quantile(double q) const;
  DurationSummary Summary() const { return {count_, Quantile(0.5), Quantile(0.99), max_us()}; }

  // the bin a duration falls in, and the bin's upper edge [us] (inf for the last)
  static int BinOf(double us);
  static double UpperEdgeUs(int bin);

 private:
  std::array<std::uint64_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  double min_us_ = 0.0, max_us_ = 0.0;
};

}  // namespace stride::common
