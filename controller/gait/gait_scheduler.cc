#include "gait/gait_scheduler.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace stride::gait {

const char* ToString(GaitMode mode) {
  switch (mode) {
    case GaitMode::kStand: return "stand";
    case GaitMode::kWalk: return "walk";
    case GaitMode::kStopping: return "stopping";
  }
  return "?";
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
  return std::clamp(swing_time(leg) / swing_duration_[leg], 0.0, 1.0);
}

double GaitScheduler::time_to_touchdown(int leg) const {
  if (stance_[leg]) return 0.0;
  return std::max(0.0, swing_duration_[leg] - swing_time(leg));
}

void GaitScheduler::Advance(double dt) {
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
    phase_ += dt / gait().stride_duration;
    const bool wrapped = phase_ >= 1.0;
    phase_ -= std::floor(phase_);
    if (mode_ == GaitMode::kWalk && wrapped && request_gait_ != gait_) {
      mode_ = GaitMode::kStopping;  // switch at the stride boundary, through stance
      pending_gait_ = request_gait_;
    }
    for (int leg = 0; leg < gait::kNumLegs; ++leg) {
      const bool pattern = PatternStance(leg);
      if (held_[leg] && pattern) held_[leg] = false;
      if (mode_ == GaitMode::kWalk) {
        next[leg] = pattern || held_[leg];
      } else {  // stopping: stance latches
        next[leg] = stance_[leg] || pattern;
      }
    }
    if (mode_ == GaitMode::kStopping &&
        std::all_of(next.begin(), next.end(), [](bool s) { return s; })) {
      mode_ = GaitMode::kStand;
      held_.fill(false);
      if (pending_gait_ < 0 && request_walk_ && request_gait_ != gait_) pending_gait_ = request_gait_;
    }
  }
  for (int leg = 0; leg < gait::kNumLegs; ++leg) {
    if (stance_[leg] && !next[leg]) {
      lifted_off_[leg] = true;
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
