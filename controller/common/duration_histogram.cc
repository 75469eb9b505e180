#include "common/duration_histogram.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace stride::common {

int DurationHistogram::BinOf(double us) {
  if (!(us >= 1.0)) return 0;
  if (us >= kMaxUs) return kBins - 1;
  int bin = std::clamp(1 + static_cast<int>(std::floor(std::log10(us) * kBinsPerDecade)), 1, kBins - 2);
  // the bin whose edges (as UpperEdgeUs computes them) hold `us`, whatever log10 rounded to
  if (us >= UpperEdgeUs(bin)) ++bin;
  if (bin > 1 && us < UpperEdgeUs(bin - 1)) --bin;
  return bin;
}

double DurationHistogram::UpperEdgeUs(int bin) {
  if (bin <= 0) return 1.0;
  if (bin >= kBins - 1) return std::numeric_limits<double>::infinity();
  return std::pow(10.0, static_cast<double>(bin) / kBinsPerDecade);
}

void DurationHistogram::Add(double us) {
  const double value = us >= 0.0 ? us : 0.0;  // NaN and negatives count as 0
  ++bins_[BinOf(value)];
  if (count_ == 0) {
    min_us_ = max_us_ = value;
  } else {
    min_us_ = std::min(min_us_, value);
    max_us_ = std::max(max_us_, value);
  }
  ++count_;
}

double DurationHistogram::Quantile(double q) const {
  if (count_ == 0) return 0.0;
  const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_));
  const std::uint64_t k = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(rank));
  std::uint64_t seen = 0;
  for (int bin = 0; bin < kBins; ++bin) {
    seen += bins_[bin];
    if (seen >= k) return std::clamp(UpperEdgeUs(bin), min_us_, max_us_);
  }
  return max_us_;
}

}  // namespace stride::common
