// DurationHistogram: median / p99 / max read from the fixed log-spaced bins against the
// exact order statistics of the same samples (a sorted copy), on seeded random samples
// of the shapes tick statistics have; count, min and max exact; no allocation in Add.
#include "common/duration_histogram.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "test_support/malloc_counter.h"

namespace stride::common {
namespace {

// the k-th smallest sample, k = max(1, ceil(q n)) (the histogram's definition)
double ExactQuantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto k = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(q * v.size())));
  return v[k - 1];
}

// one bin's width at `value`, from the bin layout stated in the header (not the code):
// 200 bins per decade above 1 us, one bin [0, 1 us) below
double BinWidthAt(double value) { return std::max(1.0, value * (std::pow(10.0, 1.0 / 200.0) - 1.0)) * (1 + 1e-9); }

void ExpectMatchesSortedReference(const std::vector<double>& samples, const char* what) {
  DurationHistogram h;
  for (double s : samples) h.Add(s);
  ASSERT_EQ(h.count(), samples.size()) << what;
  EXPECT_EQ(h.max_us(), *std::max_element(samples.begin(), samples.end())) << what;
  EXPECT_EQ(h.min_us(), *std::min_element(samples.begin(), samples.end())) << what;
  for (double q : {0.0, 0.01, 0.1, 0.5, 0.9, 0.99, 0.999, 1.0}) {
    const double exact = ExactQuantile(samples, q);
    const double estimate = h.Quantile(q);
    EXPECT_GE(estimate, exact) << what << " q " << q;
    EXPECT_LE(estimate - exact, BinWidthAt(exact)) << what << " q " << q << ": exact " << exact;
  }
  const DurationSummary s = h.Summary();
  EXPECT_EQ(s.count, samples.size());
  EXPECT_LE(s.median_us, s.p99_us);
  EXPECT_LE(s.p99_us, s.max_us);
}

TEST(DurationHistogram, QuantilesAreWithinOneBinOfTheSortedSamples) {
  std::mt19937_64 rng(20261221);
  // tick periods: 2.5 ms with a narrow jitter and a few long stalls
  std::normal_distribution<double> period(2500.0, 15.0);
  std::uniform_real_distribution<double> stall(3000.0, 40000.0);
  std::vector<double> periods;
  for (int i = 0; i < 20000; ++i) periods.push_back(i % 997 == 0 ? stall(rng) : period(rng));
  ExpectMatchesSortedReference(periods, "periods");
  // wake-up latencies: a log-normal tail from a few us to ms
  std::lognormal_distribution<double> latency(std::log(30.0), 0.8);
  std::vector<double> latencies;
  for (int i = 0; i < 20000; ++i) latencies.push_back(latency(rng));
  ExpectMatchesSortedReference(latencies, "latencies");
  // every decade the bins cover, and below 1 us
  std::uniform_real_distribution<double> exponent(-1.0, 6.99);
  std::vector<double> wide;
  for (int i = 0; i < 5000; ++i) wide.push_back(std::pow(10.0, exponent(rng)));
  ExpectMatchesSortedReference(wide, "0.1 us .. 10 s");
  // few samples: the quantile is one of them
  ExpectMatchesSortedReference({2500.0}, "one sample");
  ExpectMatchesSortedReference({2400.0, 2600.0, 9000.0}, "three samples");
}

TEST(DurationHistogram, BinEdgesHoldTheirValues) {
  for (int bin = 1; bin < DurationHistogram::kBins - 1; bin += 37) {
    const double upper = DurationHistogram::UpperEdgeUs(bin);
    EXPECT_EQ(DurationHistogram::BinOf(upper), bin + 1) << "an upper edge opens the next bin";
    EXPECT_EQ(DurationHistogram::BinOf(std::nextafter(upper, 0.0)), bin);
  }
  EXPECT_EQ(DurationHistogram::BinOf(0.5), 0);
  EXPECT_EQ(DurationHistogram::BinOf(1.0), 1);
  EXPECT_EQ(DurationHistogram::BinOf(1e7), DurationHistogram::kBins - 1);
  EXPECT_EQ(DurationHistogram::BinOf(1e9), DurationHistogram::kBins - 1);
}

TEST(DurationHistogram, BeyondTenSecondsReadsAsTheMax) {
  DurationHistogram h;
  for (int i = 0; i < 10; ++i) h.Add(2500.0);
  h.Add(3e7);
  h.Add(5e7);
  EXPECT_EQ(h.Quantile(1.0), 5e7);
  EXPECT_EQ(h.Quantile(11.0 / 12.0), 5e7) << "the 11th sample (3e7) is in the open last bin";
  EXPECT_LE(h.Quantile(0.5) - 2500.0, BinWidthAt(2500.0));
}

TEST(DurationHistogram, EmptyNegativeAndNaN) {
  DurationHistogram h;
  EXPECT_EQ(h.Summary().count, 0u);
  EXPECT_EQ(h.Quantile(0.5), 0.0);
  EXPECT_EQ(h.max_us(), 0.0);
  h.Add(-3.0);
  h.Add(std::nan(""));
  EXPECT_EQ(h.count(), 2u);
  EXPECT_EQ(h.max_us(), 0.0) << "not >= 0 counts as 0";
  h.Add(40.0);
  EXPECT_EQ(h.max_us(), 40.0);
  EXPECT_EQ(h.Quantile(1.0), 40.0);
  h.Clear();
  EXPECT_EQ(h.count(), 0u);
}

TEST(DurationHistogram, AddAndSummaryDoNotAllocate) {
  if (!testing::kMallocCounterAvailable) GTEST_SKIP() << "malloc is owned by the sanitizer";
  DurationHistogram h;
  std::size_t allocations = 0;
  DurationSummary s;
  {
    testing::MallocCounter counter;
    for (int i = 0; i < 1000; ++i) h.Add(2500.0 + i % 50);
    s = h.Summary();
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(s.count, 1000u);
}

}  // namespace
}  // namespace stride::common
