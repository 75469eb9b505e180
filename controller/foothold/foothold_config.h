// Configuration of the foothold generator (thesis ch. 3); defaults in
// config/foothold/foothold.yaml. Every field is a required key of that file: a missing,
// unknown or mistyped key, or a value failing Validate(), is a config::ConfigError naming
// file, line and key. Not real-time safe.
#pragma once

#include <Eigen/Core>
#include <string>

#include "config/strict_yaml.h"
#include "foothold/terrain_correction.h"

namespace stride::foothold {

struct FootholdConfig {
  // ---- default foothold (Sec 3.2.1): projected hip + offset, in the plane frame ----
  // offset for LF [m]; the other legs mirror it: x sign flips for hind legs, y sign for
  // right legs (ANYmal's "X" stance puts the feet slightly outside and ahead/behind the
  // HFE joints)
  Eigen::Vector2d default_offset_lf_m{0.02, 0.11};
  // ---- LIP terms ----
  // w_FF of eq 3.1 as a fraction of the leg's stance duration: w_FF = gain * T_stance [s]
  // (0.5: the foot passes under its default position in mid-stance)
  double feedforward_stance_fraction = 0.5;  // [-] in [0, 2]
  double feedback_gain = 1.0;                // w_FB of eq 3.2 [-] >= 0
  double gravity_mps2 = 9.81;                // |g| in eq 3.2 [m/s^2] > 0
  // ---- terrain correction (Sec 3.3) ----
  bool terrain_correction = true;
  double edge_sigma_m = 0.10;  // sigma of eq 3.4 [m] > 0
  // peak of eq 3.4, w / sqrt(2 pi sigma^2): the largest shift away from the edge [m]
  // (the thesis states max f = w; we configure the peak so both readings agree)
  double edge_peak_shift_m = 0.15;  // [m] >= 0
  // push back or step over (terrain_correction.h); YAML previous_distance | desired_side
  EdgeRule edge_rule = EdgeRule::kPreviousDistance;
  double step_over_critical_distance_m = 0.25;  // d_crit of Sec 3.3.3 (kPreviousDistance) [m] >= 0
  double step_over_distance_m = 0.15;           // w of eq 3.6 (beyond the edge) [m] >= 0
  // hysteresis of Sec 3.3.3's choice (not in the thesis): once a step (one previous
  // foothold) has stepped over, the rule keeps stepping over until the previous foothold
  // lies this much beyond d_crit, and once it has pushed back, it steps over only this
  // much within d_crit (desired_side: the same margin on the desired foothold's side).
  // With the previous foothold at d_crit the map's noise flipped the choice every planner
  // cycle of a swing, and the foot came down between the two targets, on the edge (a
  // 20 cm step down). 0: off [m] >= 0
  double step_over_hysteresis_m = 0.03;
  // from this swing phase on, a swing keeps the choice of its last planner cycle whatever
  // the distance (not in the thesis): the map's edge estimate near a riser moves by up to
  // 8 cm between depth frames, and a hind foot late in its swing was retargeted from the
  // push-back 0.2 m before a riser to a step-over, pulled onto the edge by the kinematic
  // polygon, and came down at the riser's foot (an 18 cm step). Earlier in the swing the
  // map's updates still change the choice (on rubble they must). 1: off [-] in [0, 1]
  double step_over_latch_phase = 0.5;
  // the unsafe-terrain search of Sec 3.3 runs from the previous foothold to the desired one
  // and on this far beyond it (the thesis: 0). A foothold just short of an edge is then
  // pushed back too: a hind shank slopes forward from its foot and hits the riser when
  // the foot lifts there. Only for a step that does not go against the commanded travel
  // (step . v_desired >= 0): a foot that a step-over put ahead of its hip steps back
  // towards it, and the search carried on past its desired foothold found the edge it
  // had crossed, so eq 3.6 stepped it back over the edge, down the step [m] >= 0
  double edge_lookahead_m = 0.10;
  // reach check of the edge correction (not in the thesis): Sec 3.3.3 chooses between the
  // push-back (eq 3.5) and the step-over (eq 3.6) by the previous foothold's distance to
  // the edge only. When its choice leaves the leg out of reach during the coming stance
  // (the HFE-to-foothold distance along the hip's predicted path outside
  // [min_leg_length_m, max_leg_length_m]) and the other correction is closer to reach,
  // the other one is used. On stairs the push-back leaves a hind foot a tread behind
  // while the front feet climb on, three rises below them: no pitch within the tilt
  // limit then keeps both pairs within reach. Off in the shipped config: on the slanted
  // step it sent RF over the edge and the trot fell, and on the stairs it did not make
  // the climb by itself.
  bool edge_reach_check = false;
  // pair rise rules (not in the thesis), on the terrain height difference between a
  // leg's corrected foothold and the previous footholds of the other pair (front vs
  // hind), the "rise". On stairs (0.15 m rise, 0.30 m run) the thesis's rule lets a
  // front foot climb a third tread above the hind feet (0.45 m: no torso pitch within
  // the tilt limit keeps both pairs in reach) while a hind foot is pushed back from its
  // first edge and the robot falls.
  // hold: a step-over with a rise above max_pair_rise_m is held before the edge
  // (HoldBeforeEdge) when that lowers the rise. The pairs 0.6 m apart span 0.6 sin 12 deg
  // of pitch plus 0.22 m of leg length range = 0.345 m. 0: off [m] >= 0
  double max_pair_rise_m = 0.38;
  // catch up: a push-back with a rise above catch_up_pair_rise_m steps over instead when
  // that lowers the rise (the trailing pair follows; without it a held front pair and a
  // pushed-back hind pair stop the robot). Never a step-over turned into a hold: the
  // leading pair is only held by the limit above. 0: off [m], in [0, max_pair_rise_m]
  // when both are on
  double catch_up_pair_rise_m = 0.25;
  // a held foot stays this far short of the unsafe band's entry (HoldBeforeEdge). On
  // stairs a held front foot stands while the hip passes over it: the shank, inclined
  // forward from the foot, reaches the next tread's nosing when the foot is closer than
  // about 0.12 m to the riser. At least placement_clearance_m [m]
  double hold_margin_m = 0.10;
  // safe landing of a step-over (not in the thesis): eq 3.6's point moves on along r_hat
  // (at most 2 step_over_distance_m) to the first point with placement_clearance_m
  // of safe terrain (the band the score marks past an edge is wider than w when the map
  // puts the riser early), and a step-over whose point pulled into the kinematic polygon
  // is unsafe is held before the edge instead when the held point pulled into the
  // polygon is safe (the QP would put the step-over on the edge)
  bool step_over_safe_landing = true;
  // ---- foothold QP (eq 3.7-3.9) ----
  Eigen::Vector2d corrected_weight{1.0, 1.0};  // diag W_Corr of eq 3.8 [1/m^2] >= 0
  Eigen::Vector2d previous_weight{0.1, 0.1};   // diag W_Prev of eq 3.9 [1/m^2] >= 0
  // kinematic polygon around each projected hip: a regular polygon inscribed in the
  // circle of radius sqrt(L^2 - h^2) (L = max_leg_length_m, h = hip height above the
  // plane along gravity), clamped to [min, max]
  double max_leg_length_m = 0.60;      // [m] hip (HFE) to foothold, > 0
  double min_leg_length_m = 0.30;      // [m] hip (HFE) to foothold, the reach check's lower bound, in (0, max)
  double min_polygon_radius_m = 0.05;  // [m] > 0
  double max_polygon_radius_m = 0.30;  // [m] >= min
  int polygon_num_edges = 8;           // [-] in [3, 64]
  // ---- placement on the map (terrain_placement.h) ----
  // safe terrain needed around a foot centre: the cells this far from it in 8 directions
  // must be safe too (0: the centre's cell only) [m] >= 0
  double placement_clearance_m = 0.04;
  // plane fit: below this scatter (geometric-mean variance) the plane is horizontal
  double plane_collinear_tolerance_m2 = 1e-6;  // [m^2] > 0

  bool operator==(const FootholdConfig&) const = default;
};

// Throws std::invalid_argument with an actionable message.
void Validate(const FootholdConfig& config);

// Reads a mapping with exactly the fields of FootholdConfig (calls Finish()).
FootholdConfig ReadFootholdConfig(const config::StrictMap& map);
// A file whose root has the single key `foothold`.
FootholdConfig LoadFootholdConfigFile(const std::string& path);
FootholdConfig LoadFootholdConfigString(const std::string& yaml, const std::string& name);

}  // namespace stride::foothold
