// Gait patterns as data and the contact schedules derived from them.
//
// A gait pattern is periodic in the stride phase s in [0, 1). Leg i is in stance for
// s in [phase_offset_i, phase_offset_i + duty_factor_i) (mod 1) and swings otherwise, so
// phase_offset is the stride phase of touch-down and duty_factor the stance fraction.
// A contact schedule is the sequence of contact phases (constant stance sets) that a
// pattern produces over a time horizon starting at a given stride phase; phases in which
// no leg is in stance are full-flight phases (thesis Sec 4.2.4: free-fall junctions).
//
// Not real-time safe: LoadGaitPattern reads a file; BuildContactSchedule allocates.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "hal/robot_types.h"

namespace stride::gait {

// Leg order used everywhere in stride: left-front, right-front, left-hind, right-hind.
enum class Leg : int { kLF = 0, kRF = 1, kLH = 2, kRH = 3 };
inline constexpr int kNumLegs = hal::kNumLegs;
inline constexpr const auto& kLegNames = hal::kLegNames;

struct GaitPattern {
  std::string name;                             // e.g. "trot"
  double stride_duration = 1.0;                 // [s] one full gait cycle, (0, 10]
  double horizon = 1.0;                         // [s] default optimization horizon (Table 6.3), (0, 10]
  std::array<double, kNumLegs> phase_offset{};  // [-] touch-down stride phase in [0, 1)
  std::array<double, kNumLegs> duty_factor{};   // [-] stance fraction in [0, 1]
  // touch-down events from the contact estimate in this gait (gait_scheduler.h); optional
  // key `touchdown_events`, default true
  bool touchdown_events = true;
};

// Throws std::invalid_argument with an actionable message if the pattern is malformed
// (non-positive durations, offsets outside [0, 1), duty factors outside [0, 1]).
void Validate(const GaitPattern& pattern);

// True if leg `leg` is in stance at stride phase `phase` (any real; taken mod 1).
bool InStance(const GaitPattern& pattern, int leg, double phase);

// Reads a pattern from a strict YAML file (keys: name, stride_duration [s], horizon [s],
// legs: {LF|RF|LH|RH: {phase_offset, duty_factor}}). Unknown or missing keys throw
// config::ConfigError naming file:line and key; semantic errors also name the file.
GaitPattern LoadGaitPattern(const std::string& path);

// One contact phase: constant stance set over [t_start, t_start + duration).
struct ContactPhase {
  double t_start = 0.0;                 // [s] relative to the start of the horizon
  double duration = 0.0;                // [s]
  std::array<bool, kNumLegs> stance{};  // true: foot on the ground
  int num_stance() const;
  bool full_flight() const { return num_stance() == 0; }
};

struct ContactSchedule {
  double horizon = 0.0;              // [s] sum of the phase durations
  double start_phase = 0.0;          // [-] stride phase at t = 0
  std::vector<ContactPhase> phases;  // in time order, contiguous, covering [0, horizon)
  bool has_full_flight() const;
};

// Derives the contact schedule over `horizon` [s] (<= 0: pattern.horizon) starting at
// stride phase `start_phase`. Contact events closer than `min_phase_duration` [s] to the
// previous event are merged into it, so no phase is shorter than that (except that the
// last phase may be clipped by the horizon, and is then merged into its predecessor if
// shorter than min_phase_duration).
ContactSchedule BuildContactSchedule(const GaitPattern& pattern, double start_phase = 0.0, double horizon = -1.0,
                                     double min_phase_duration = 1e-3);

}  // namespace stride::gait
