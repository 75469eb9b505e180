#include "gait/gait_pattern.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "config/strict_yaml.h"

namespace stride::gait {
namespace {

double Wrap01(double s) {
  double w = s - std::floor(s);
  if (w >= 1.0) w = 0.0;
  return w;
}

[[noreturn]] void Fail(const GaitPattern& p, const std::string& what) {
  throw std::invalid_argument("gait '" + p.name + "': " + what);
}

// the timing keys and one leg's keys apart, so that a loader error names their line
void ValidateTiming(const GaitPattern& p) {
  if (!(p.stride_duration > 0.0)) Fail(p, "stride_duration must be > 0 s");
  if (!(p.horizon > 0.0)) Fail(p, "horizon must be > 0 s");
}

void ValidateLeg(const GaitPattern& p, int i) {
  const std::string leg = kLegNames[i];
  if (!(p.phase_offset[i] >= 0.0 && p.phase_offset[i] < 1.0)) {
    Fail(p, "legs." + leg + ".phase_offset must be in [0, 1)");
  }
  if (!(p.duty_factor[i] >= 0.0 && p.duty_factor[i] <= 1.0)) {
    Fail(p, "legs." + leg + ".duty_factor must be in [0, 1]");
  }
}

}  // namespace

void Validate(const GaitPattern& p) {
  ValidateTiming(p);
  for (int i = 0; i < kNumLegs; ++i) ValidateLeg(p, i);
}

bool InStance(const GaitPattern& p, int leg, double phase) {
  const double d = p.duty_factor[leg];
  if (d >= 1.0) return true;
  if (d <= 0.0) return false;
  return Wrap01(phase - p.phase_offset[leg]) < d;
}

GaitPattern LoadGaitPattern(const std::string& path) {
  const config::StrictMap root(config::LoadYamlFile(path), path, "");
  GaitPattern p;
  p.name = root.Required<std::string>("name");
  p.stride_duration = root.RequiredNumber("stride_duration", config::OpenClosed(0, 10));
  p.horizon = root.RequiredNumber("horizon", config::OpenClosed(0, 10));
  p.touchdown_events = root.Optional<bool>("touchdown_events", true);
  root.CheckValid([&] { ValidateTiming(p); });
  const config::StrictMap legs = root.Map("legs");
  for (int i = 0; i < kNumLegs; ++i) {
    const config::StrictMap leg = legs.Map(kLegNames[i]);
    p.phase_offset[i] = leg.RequiredNumber("phase_offset", config::ClosedOpen(0, 1));
    p.duty_factor[i] = leg.RequiredNumber("duty_factor", config::Closed(0, 1));
    leg.Finish();
    leg.CheckValid([&] { ValidateLeg(p, i); });
  }
  legs.Finish();
  root.Finish();
  return p;
}

int ContactPhase::num_stance() const { return static_cast<int>(std::count(stance.begin(), stance.end(), true)); }

bool ContactSchedule::has_full_flight() const {
  return std::any_of(phases.begin(), phases.end(), [](const ContactPhase& ph) { return ph.full_flight(); });
}

ContactSchedule BuildContactSchedule(const GaitPattern& p, double start_phase, double horizon,
                                     double min_phase_duration) {
  Validate(p);
  if (horizon <= 0.0) horizon = p.horizon;
  const double T = p.stride_duration;
  // contact events (touch-down and lift-off) of every leg inside (0, horizon)
  std::vector<double> events;
  const int strides = static_cast<int>(std::ceil(horizon / T)) + 2;
  for (int i = 0; i < kNumLegs; ++i) {
    const double d = p.duty_factor[i];
    if (d <= 0.0 || d >= 1.0) continue;
    for (const double ev : {p.phase_offset[i], p.phase_offset[i] + d}) {
      // event times t with start_phase + t / T = ev (mod 1)
      const double t0 = Wrap01(ev - start_phase) * T;
      for (int k = -1; k < strides; ++k) {
        const double t = t0 + k * T;
        if (t > 0.0 && t < horizon) events.push_back(t);
      }
    }
  }
  std::sort(events.begin(), events.end());
  std::vector<double> bounds = {0.0};
  for (const double t : events) {
    if (t - bounds.back() >= min_phase_duration) bounds.push_back(t);
  }
  if (horizon - bounds.back() < min_phase_duration && bounds.size() > 1) bounds.pop_back();
  bounds.push_back(horizon);

  ContactSchedule s;
  s.horizon = horizon;
  s.start_phase = Wrap01(start_phase);
  for (size_t k = 0; k + 1 < bounds.size(); ++k) {
    ContactPhase ph;
    ph.t_start = bounds[k];
    ph.duration = bounds[k + 1] - bounds[k];
    // the stance set is evaluated in the middle of the phase, away from the events
    const double mid = start_phase + (ph.t_start + 0.5 * ph.duration) / T;
    for (int i = 0; i < kNumLegs; ++i) ph.stance[i] = InStance(p, i, mid);
    // merge with the previous phase if the stance set did not change (merged events)
    if (!s.phases.empty() && s.phases.back().stance == ph.stance) {
      s.phases.back().duration += ph.duration;
    } else {
      s.phases.push_back(ph);
    }
  }
  return s;
}

}  // namespace stride::gait
