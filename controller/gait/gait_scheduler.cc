#include "gait/gait_scheduler.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "config/strict_field.h"
#include "config/strict_yaml.h"

namespace stride::gait {

const char* ToString(GaitMode mode) {
  switch (mode) {
    case GaitMode::kStand: return "stand";
    case GaitMode::kWalk: return "walk";
    case GaitMode::kStopping: return "stopping";
  }
  return "?";
}

void Validate(const TouchdownConfig& c) {
  if (!(c.early_min_swing_phase >= 0.0 && c.early_min_swing_phase <= 1.0)) {
    throw std::invalid_argument("touchdown config: early_min_swing_phase must be in [0, 1]");
  }
  if (!(c.max_extension_s >= 0.0 && std::isfinite(c.max_extension_s))) {
    throw std::invalid_argument("touchdown config: max_extension_s must be finite and >= 0");
  }
  if (!(c.on_time_window_s >= 0.0 && c.on_time_window_s <= c.max_extension_s)) {
    throw std::invalid_argument("touchdown config: on_time_window_s must be in [0, max_extension_s]");
  }
}

TouchdownConfig ReadTouchdownConfig(const config::StrictMap& m) {
  TouchdownConfig c;
  STRIDE_READ(m, c, use_contact);
  STRIDE_READ(m, c, early_min_swing_phase, config::Closed(0, 1));
  STRIDE_READ(m, c, max_extension_s, config::Closed(0, 1));
  STRIDE_READ(m, c, on_time_window_s, config::Closed(0, 1));
  STRIDE_READ(m, c, hold_clock_while_extending);
  m.Finish();
  m.CheckValid([&] { Validate(c); });
  return c;
}

void GaitScheduler::Configure(const std::vector<gait::GaitPattern>* gaits, const TouchdownConfig& touchdown) {
  Validate(touchdown);
  Configure(gaits);
  touchdown_ = touchdown;
}

void GaitScheduler::Configure(const std::vector<gait::GaitPattern>* gaits) {
  if (gaits == nullptr || gaits->empty()) throw std::invalid_argument("GaitScheduler: no gait patterns");
  for (const auto& g : *gaits) gait::Validate(g);
  gaits_ = gaits;
  *this = GaitScheduler{};
  gaits_ = gaits;
}

int GaitScheduler::FindGait(const std::string& name) const {
  for (size_t i = 0; i < gaits_->size(); ++i) {
    if ((*gaits_)[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

void GaitScheduler::SetRequest(bool walk, int gait) {
  request_walk_ = walk;
  if (gait >= 0 && gait < static_cast<int>(gaits_->size())) request_gait_ = gait;
}

void GaitScheduler::StartGait(int gait) {
  gait_ = gait;
  mode_ = GaitMode::kWalk;
  phase_ = 0.0;
  pending_gait_ = -1;
  for (int leg = 0; leg < gait::kNumLegs; ++leg) held_[leg] = !PatternStance(leg);
}

double GaitScheduler::swing_phase(int leg) const {
  if (stance_[leg] || swing_duration_[leg] <= 0.0) return 0.0;
  if (extending_[leg]) return 1.0;
  return std::clamp(swing_time(leg) / swing_duration_[leg], 0.0, 1.0);
}

double GaitScheduler::time_to_touchdown(int leg) const {
  if (stance_[leg] || extending_[leg]) return 0.0;
  return std::max(0.0, swing_duration_[leg] - swing_time(leg));
}

void GaitScheduler::Advance(double dt) { Step(dt, nullptr); }

void GaitScheduler::Advance(double dt, const std::array<bool, gait::kNumLegs>& contact) { Step(dt, &contact); }

bool GaitScheduler::ApplyContact(int leg, bool nominal, const std::array<bool, gait::kNumLegs>* contact) {
  if (extending_[leg]) {
    // late touch-down, missed touch-down, or blind (a copy predicting: nominal stance)
    if (contact == nullptr) {
      extending_[leg] = false;
      return true;
    }
    if ((*contact)[leg]) {
      // within on_time_window_s: the estimate's lag, not a late foot
      if (time_ - extension_start_[leg] > touchdown_.on_time_window_s) ++counters_.late_touchdowns;
      extending_[leg] = false;
      return true;
    }
    if (time_ - extension_start_[leg] >= touchdown_.max_extension_s || !nominal) {
      ++counters_.missed_touchdowns;
      extending_[leg] = false;
      return true;
    }
    return false;
  }
  if (contact == nullptr || stance_[leg] || !gait().touchdown_events) return nominal;
  if (nominal) {
    // the planned touch-down: without contact the swing extends
    if ((*contact)[leg]) return true;
    if (touchdown_.max_extension_s <= 0.0) {
      ++counters_.missed_touchdowns;
      return true;
    }
    extending_[leg] = true;
    extension_start_[leg] = time_;
    return false;
  }
  if (!(*contact)[leg]) left_ground_[leg] = true;
  const double alpha = swing_duration_[leg] > 0.0 ? (time_ - liftoff_time_[leg]) / swing_duration_[leg] : 0.0;
  if ((*contact)[leg] && left_ground_[leg] && alpha >= touchdown_.early_min_swing_phase) {
    // early touch-down: stance now, held until the pattern's stance (kWalk)
    ++counters_.early_touchdowns;
    held_[leg] = true;
    return true;
  }
  return false;
}

bool GaitScheduler::LiftoffWaitsForExtension(double next_phase, const std::array<bool, gait::kNumLegs>* contact) const {
  if (contact == nullptr || !touchdown_.hold_clock_while_extending) return false;
  bool any_extending = false, any_swinging = false, liftoff_due = false;
  for (int leg = 0; leg < gait::kNumLegs; ++leg) {
    any_extending = any_extending || extending_[leg];
    any_swinging = any_swinging || (!stance_[leg] && !extending_[leg]);
    liftoff_due = liftoff_due || (stance_[leg] && !held_[leg] && !gait::InStance(gait(), leg, next_phase));
  }
  return any_extending && !any_swinging && liftoff_due;
}

void GaitScheduler::Step(double dt, const std::array<bool, gait::kNumLegs>* contact) {
  lifted_off_.fill(false);
  touched_down_.fill(false);
  if (gaits_ == nullptr || !(dt > 0.0)) return;
  time_ += dt;
  // requests
  if (mode_ == GaitMode::kStand) {
    if (request_walk_) StartGait(pending_gait_ >= 0 ? pending_gait_ : request_gait_);
  } else if (mode_ == GaitMode::kWalk && !request_walk_) {
    mode_ = GaitMode::kStopping;
    pending_gait_ = -1;
  }
  std::array<bool, gait::kNumLegs> next = stance_;
  if (mode_ != GaitMode::kStand) {
    // the clock stands while a late foot extends and a lift-off is due (see the header)
    const double advanced = phase_ + dt / gait().stride_duration;
    if (mode_ == GaitMode::kWalk && LiftoffWaitsForExtension(advanced - std::floor(advanced), contact)) {
      counters_.clock_held_s += dt;
    } else {
      phase_ = advanced;
    }
    const bool wrapped = phase_ >= 1.0;
    phase_ -= std::floor(phase_);
    if (mode_ == GaitMode::kWalk && wrapped && request_gait_ != gait_) {
      mode_ = GaitMode::kStopping;  // switch at the stride boundary, through stance
      pending_gait_ = request_gait_;
    }
    for (int leg = 0; leg < gait::kNumLegs; ++leg) {
      const bool pattern = PatternStance(leg);
      if (held_[leg] && pattern) held_[leg] = false;
      // stopping: stance latches
      const bool nominal = mode_ == GaitMode::kWalk ? pattern || held_[leg] : stance_[leg] || pattern;
      next[leg] = ApplyContact(leg, nominal, contact);
    }
    if (mode_ == GaitMode::kStopping && std::all_of(next.begin(), next.end(), [](bool s) { return s; })) {
      mode_ = GaitMode::kStand;
      held_.fill(false);
      if (pending_gait_ < 0 && request_walk_ && request_gait_ != gait_) pending_gait_ = request_gait_;
    }
  }
  for (int leg = 0; leg < gait::kNumLegs; ++leg) {
    if (stance_[leg] && !next[leg]) {
      lifted_off_[leg] = true;
      left_ground_[leg] = false;
      liftoff_time_[leg] = time_;
      // until the pattern's touch-down (the lift-off is seen up to one dt late)
      double remaining = gait().phase_offset[leg] - phase_;
      remaining -= std::floor(remaining);
      swing_duration_[leg] = std::max(dt, remaining * gait().stride_duration + dt);
    }
    if (!stance_[leg] && next[leg]) touched_down_[leg] = true;
  }
  stance_ = next;
}

}  // namespace stride::gait
