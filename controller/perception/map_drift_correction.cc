#include "perception/map_drift_correction.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace stride::perception {
namespace {

void Require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("map_drift_correction.") + field + ": " + what);
}

// the height under one contact point: the mean of the known cells of the square around it
// and their spread; false when the centre cell is unknown or too uncertain
struct Patch {
  double mean = 0.0, spread = 0.0;
};
bool SamplePatch(const ElevationMap& map, const Eigen::Vector3d& p, const MapDriftCorrectionConfig& c, Patch* patch) {
  if (!p.allFinite()) return false;
  const int kx = map.GlobalIndexX(p.x()), ky = map.GlobalIndexY(p.y());
  if (!map.InWindow(kx, ky) || !map.IsValid(kx, ky) || !(map.Variance(kx, ky) <= c.max_cell_variance_m2)) {
    return false;
  }
  const int n = static_cast<int>(std::ceil(c.neighbourhood_radius_m / map.resolution() - 1e-9));
  double sum = 0.0, lo = map.Height(kx, ky), hi = lo;
  int count = 0;
  for (int ix = kx - n; ix <= kx + n; ++ix) {
    for (int iy = ky - n; iy <= ky + n; ++iy) {
      if (!map.InWindow(ix, iy) || !map.IsValid(ix, iy)) continue;
      const double h = map.Height(ix, iy);
      sum += h;
      lo = std::min(lo, h);
      hi = std::max(hi, h);
      ++count;
    }
  }
  patch->mean = sum / count;  // count >= 1: the centre cell
  patch->spread = hi - lo;
  return std::isfinite(patch->mean);
}

}  // namespace

void ValidateMapDriftCorrectionConfig(const MapDriftCorrectionConfig& c) {
  Require(c.gain > 0.0 && c.gain <= 1.0, "gain", "must be in (0, 1]");
  Require(c.deadband_m >= 0.0 && c.deadband_m <= 0.1, "deadband_m", "must be in [0, 0.1]");
  Require(c.rate_gain >= 0.0 && c.rate_gain <= 10.0, "rate_gain", "must be in [0, 10]");
  Require(c.max_rate_mps > 0.0 && std::isfinite(c.max_rate_mps), "max_rate_mps", "must be positive");
  Require(c.max_dt_s > 0.0 && std::isfinite(c.max_dt_s), "max_dt_s", "must be positive");
  Require(c.max_residual_m > 0.0 && std::isfinite(c.max_residual_m), "max_residual_m", "must be positive");
  Require(c.max_cell_variance_m2 > 0.0 && std::isfinite(c.max_cell_variance_m2), "max_cell_variance_m2",
          "must be positive");
  Require(c.neighbourhood_radius_m >= 0.0 && c.neighbourhood_radius_m <= 0.5, "neighbourhood_radius_m",
          "must be in [0, 0.5]");
  Require(c.max_local_spread_m > 0.0 && std::isfinite(c.max_local_spread_m), "max_local_spread_m", "must be positive");
  Require(c.min_feet >= 1 && c.min_feet <= kDriftFeet, "min_feet", "must be in [1, 4]");
}

void MapDriftCorrector::Configure(const MapDriftCorrectionConfig& config) {
  ValidateMapDriftCorrectionConfig(config);
  config_ = config;
  configured_ = true;
  Reset();
}

void MapDriftCorrector::Reset() {
  have_previous_ = false;
  previous_t_s_ = 0.0;
  offset_m_ = 0.0;
  rate_mps_ = 0.0;
  counters_ = {};
}

MapDriftUpdate MapDriftCorrector::Update(ElevationMap& map, const std::array<Eigen::Vector3d, kDriftFeet>& p_contact,
                                         std::uint8_t stance_mask, double t_s) {
  MapDriftUpdate u;
  u.offset_m = offset_m_;
  if (!configured_) return u;
  ++counters_.updates;
  double sum = 0.0;
  for (int leg = 0; leg < kDriftFeet; ++leg) {
    u.residual_m[leg] = NAN;
    Patch patch;
    if ((stance_mask & (1u << leg)) == 0) {
      u.foot[leg] = DriftFoot::kSwing;
    } else if (!SamplePatch(map, p_contact[leg], config_, &patch)) {
      u.foot[leg] = DriftFoot::kUnknownCell;
    } else {
      u.residual_m[leg] = patch.mean - p_contact[leg].z();
      if (patch.spread > config_.max_local_spread_m) {
        u.foot[leg] = DriftFoot::kEdge;
      } else if (!(std::abs(u.residual_m[leg]) <= config_.max_residual_m)) {
        u.foot[leg] = DriftFoot::kGated;
      } else {
        u.foot[leg] = DriftFoot::kUsed;
        sum += u.residual_m[leg];
        ++u.feet_used;
      }
    }
    ++counters_.feet[static_cast<int>(u.foot[leg])];
  }
  // the rate bound's time: since the previous update, at most max_dt_s (the first: max_dt_s)
  const double dt =
      have_previous_ && std::isfinite(t_s) ? std::clamp(t_s - previous_t_s_, 0.0, config_.max_dt_s) : config_.max_dt_s;
  if (std::isfinite(t_s)) {
    previous_t_s_ = t_s;
    have_previous_ = true;
  }
  u.mean_residual_m = u.feet_used > 0 ? sum / u.feet_used : NAN;
  // the drift rate: integral of the residual beyond the deadband (PI), bounded; without
  // feet it goes on
  const bool measured = u.feet_used >= config_.min_feet;
  double r = 0.0;
  if (measured) {
    ++counters_.corrections;
    r = std::copysign(std::max(std::abs(u.mean_residual_m) - config_.deadband_m, 0.0), u.mean_residual_m);
    rate_mps_ = std::clamp(rate_mps_ - config_.rate_gain * r, -config_.max_rate_mps, config_.max_rate_mps);
  }
  const double step = config_.max_rate_mps * dt;
  double shift = rate_mps_ * dt - config_.gain * r;
  if (std::abs(shift) > step) {
    shift = std::copysign(step, shift);
    ++counters_.rate_limited;
  }
  u.rate_mps = rate_mps_;
  if (!config_.enabled || shift == 0.0) return u;
  map.ShiftHeights(shift);
  offset_m_ += shift;
  u.shift_m = shift;
  u.offset_m = offset_m_;
  return u;
}

}  // namespace stride::perception
