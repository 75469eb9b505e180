// Gait scheduler of the locomotion pipeline: a phase clock over a gait pattern
// (gait/gait_pattern.h) with smooth start/stop and gait switching.
//
// Modes:
//   kStand    all four feet in stance, the clock stopped.
//   kWalk     the stride phase s advances by dt / stride_duration; leg i is in stance
//             when the pattern says so. Starting (stand -> walk) begins at s = 0 with
//             every leg that the pattern has in swing there *held* in stance until its
//             touch-down phase (so no leg lifts off mid-way through a swing: the first
//             lift-offs are regular lift-off events of the pattern).
//   kStopping a stop request (walk -> stand), or a gait change reaching the stride
//             boundary (s wraps to 0): legs in stance stay there, swing legs finish their
//             swing and then stay in stance; once all four stand the mode is kStand
//             (and a pending gait starts right away, as above).
// So a gait switch happens at a stride boundary of the old gait, through one brief
// all-stance instant.
//
// Contact events (optional: Advance(dt, contact) with a contact estimate per leg; plain
// Advance(dt) is the blind schedule above, bit-for-bit). The stride clock stays common
// to all legs and is never shifted, so the legs keep the pattern's coordination (the
// support polygons the motion plan was made for) and every lift-off stays at its
// pattern time; only the moment a swing ends adapts (as in the MIT Cheetah's and
// ANYmal's event-based gait scheduling):
//   early touch-down  contact while the pattern still swings and the swing phase is at
//                     least early_min_swing_phase: the leg is in stance now and held
//                     there until its pattern stance begins (it then lifts off at the
//                     pattern's lift-off: the stance lasts longer by the time saved).
//                     Contacts before that phase (the foot leaving the ground, the
//                     estimate's lag after lift-off) are ignored, and so is a contact
//                     the estimate has reported without a break since lift-off: only a
//                     contact that begins in the swing (after at least one tick
//                     without contact) ends it early. (The momentum observer reads
//                     30-80 N on a foot that has just left the ground while the leg
//                     accelerates; with hysteresis that can stay "contact" through the
//                     whole swing, and a static walk on stairs then put a front foot
//                     down in the air, 24 cm above the ground, and fell.)
//   late touch-down   the pattern's touch-down came without contact: the leg stays in
//                     swing, "extending" (in_extension), until contact (a late
//                     touch-down) or max_extension_s (a missed touch-down: stance anyway),
//                     or at the latest when the pattern's stance of the leg ends (also
//                     missed: the leg stands for that tick). The stance is then shorter.
//                     A contact within on_time_window_s is the estimate's lag: counted
//                     neither late nor missed.
//   holding the clock (hold_clock_while_extending): while a leg extends and no other
//                     leg is in a regular swing, the stride clock stops at the tick a
//                     lift-off of another leg would come, until the late foot has landed
//                     or its extension has run out: in a trot the other pair would lift
//                     off and leave one stance foot, in a static walk the next leg would
//                     lift off while the late one is still in the air. A late foot that
//                     lands before the next lift-off changes nothing (the usual late
//                     touch-down of a few ticks). A gait with a flight phase (a pair still
//                     swinging) is not held: it cannot wait in the air. The clock stops
//                     at most max_extension_s per swing; the whole schedule after it is
//                     later by the time held (TouchdownCounters::clock_held_s).
//   Contact input has no effect on stance legs (no early lift-off).
// An Advance(dt) without contact input while a leg extends ends the extension at once
// (stance, no counter): a copy advanced blind predicts the nominal schedule.
//
// The scheduler is a small value type (copyable): the planner copies it and advances
// the copy to predict the contact schedule over its horizon, which is therefore exactly
// what the 400 Hz loop will execute for an unchanged operator request.
// Configure allocates; everything else is real-time safe (no allocation, no throw).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "gait/gait_pattern.h"

namespace stride::config {
class StrictMap;
}  // namespace stride::config

namespace stride::gait {

enum class GaitMode { kStand, kWalk, kStopping };
const char* ToString(GaitMode mode);

// Contact-event rules of the scheduler (config/estimation/contact.yaml, `touchdown`).
struct TouchdownConfig {
  bool use_contact = true;                 // the controller feeds its contact estimate to Advance
  double early_min_swing_phase = 0.5;      // [-] swing phase from which a contact ends the swing, [0, 1]
  double max_extension_s = 0.25;           // [s] longest swing extension after the planned touch-down, >= 0
  double on_time_window_s = 0.03;          // [s] contact this soon after the planned touch-down is on time
                                           // (the estimate's lag; not counted late), in [0, max_extension_s]
  bool hold_clock_while_extending = true;  // the stride clock stops while a leg extends
  bool operator==(const TouchdownConfig&) const = default;
};
// Throws std::invalid_argument naming the field.
void Validate(const TouchdownConfig& config);
// Reads the keys use_contact, early_min_swing_phase, max_extension_s, on_time_window_s,
// hold_clock_while_extending of `map` strictly (throws
// config::ConfigError naming file:line and key).
TouchdownConfig ReadTouchdownConfig(const config::StrictMap& map);

struct TouchdownCounters {
  int early_touchdowns = 0;   // swings ended by contact before the planned touch-down
  int late_touchdowns = 0;    // swings ended by contact during an extension
  int missed_touchdowns = 0;  // extensions that ran out without contact
  double clock_held_s = 0.0;  // [s] total time the stride clock stood still for extending legs
};

class GaitScheduler {
 public:
  // `gaits` must outlive the scheduler and its copies. Throws std::invalid_argument if
  // it is empty or a pattern is invalid.
  void Configure(const std::vector<gait::GaitPattern>* gaits);
  // The same with contact-event rules (also throws for an invalid `touchdown`).
  void Configure(const std::vector<gait::GaitPattern>* gaits, const TouchdownConfig& touchdown);
  // Index of the gait named `name`, or -1.
  int FindGait(const std::string& name) const;

  // Operator request: walk with gait index `gait` (ignored when out of range), or stand.
  void SetRequest(bool walk, int gait);
  // Advances the clock by dt [s] (> 0) and updates contacts and events (blind: the
  // pattern's schedule).
  void Advance(double dt);
  // The same with this tick's contact estimate per leg (true: foot on the ground), for
  // early and late touch-downs (see above).
  void Advance(double dt, const std::array<bool, gait::kNumLegs>& contact);

  GaitMode mode() const { return mode_; }
  int gait_index() const { return gait_; }
  const gait::GaitPattern& gait() const { return (*gaits_)[gait_]; }
  double phase() const { return phase_; }  // stride phase in [0, 1)
  double time() const { return time_; }    // s since Configure (sum of dt)
  bool stance(int leg) const { return stance_[leg]; }
  const std::array<bool, gait::kNumLegs>& stance() const { return stance_; }
  // events of the last Advance
  bool lifted_off(int leg) const { return lifted_off_[leg]; }
  bool touched_down(int leg) const { return touched_down_[leg]; }
  // swing legs: time since lift-off and planned swing duration [s]
  double swing_time(int leg) const { return time_ - liftoff_time_[leg]; }
  double swing_duration(int leg) const { return swing_duration_[leg]; }
  // swing phase alpha in [0, 1] (0 in stance, 1 in extension)
  double swing_phase(int leg) const;
  // time until the current swing of the leg touches down according to its pattern
  // (0 for stance legs and in extension) [s]
  double time_to_touchdown(int leg) const;
  // late touch-down: the leg swings on past its planned touch-down (stance(leg) false)
  bool in_extension(int leg) const { return extending_[leg]; }
  // time since the planned touch-down while extending, else 0 [s]
  double time_in_extension(int leg) const { return extending_[leg] ? time_ - extension_start_[leg] : 0.0; }
  const TouchdownCounters& touchdown_counters() const { return counters_; }
  int early_touchdowns() const { return counters_.early_touchdowns; }
  int late_touchdowns() const { return counters_.late_touchdowns; }
  int missed_touchdowns() const { return counters_.missed_touchdowns; }
  const TouchdownConfig& touchdown_config() const { return touchdown_; }

 private:
  void StartGait(int gait);
  void Step(double dt, const std::array<bool, gait::kNumLegs>* contact);
  // contact rules of one leg: `nominal` is the blind decision, returns the stance
  bool ApplyContact(int leg, bool nominal, const std::array<bool, gait::kNumLegs>* contact);
  bool PatternStance(int leg) const { return gait::InStance(gait(), leg, phase_); }
  // the hold above: true when advancing the clock to `next_phase` would lift a leg off
  // while another leg extends (contact-event mode only)
  bool LiftoffWaitsForExtension(double next_phase, const std::array<bool, gait::kNumLegs>* contact) const;

  const std::vector<gait::GaitPattern>* gaits_ = nullptr;
  GaitMode mode_ = GaitMode::kStand;
  int gait_ = 0;
  int pending_gait_ = -1;  // gait to start when kStand is reached
  bool request_walk_ = false;
  int request_gait_ = 0;
  double phase_ = 0.0;
  double time_ = 0.0;
  std::array<bool, gait::kNumLegs> stance_{true, true, true, true};
  std::array<bool, gait::kNumLegs> held_{};
  std::array<bool, gait::kNumLegs> lifted_off_{};
  std::array<bool, gait::kNumLegs> touched_down_{};
  std::array<double, gait::kNumLegs> liftoff_time_{};
  std::array<double, gait::kNumLegs> swing_duration_{};
  TouchdownConfig touchdown_;
  TouchdownCounters counters_;
  std::array<bool, gait::kNumLegs> extending_{};
  std::array<double, gait::kNumLegs> extension_start_{};
  std::array<bool, gait::kNumLegs> left_ground_{};  // the estimate read no contact since lift-off
};

}  // namespace stride::gait
