# Foothold generator for lateral-pair gaits (pace, flying pace): the defaults of
# config/foothold/foothold.yaml with a narrower stance, so the CoM sway over the lateral
# support line stays small.
foothold:
  default_offset_lf_m: [0.02, -0.04]  # [m] narrow stance for lateral-pair gaits (pace): feet 0.15 m from the centre line
  feedforward_stance_fraction: 0.5    # [-] w_FF = this * stance duration (eq 3.1)
  feedback_gain: 1.0                  # [-] w_FB (eq 3.2)
  gravity_mps2: 9.81                  # [m/s^2]
  terrain_correction: true
  edge_sigma_m: 0.05                  # [m] sigma (eq 3.4)
  edge_peak_shift_m: 0.08             # [m] largest push away from an edge (eq 3.4 peak)
  edge_rule: previous_distance       # push back or step over (Sec 3.3.3): previous_distance (the thesis) | desired_side
  step_over_critical_distance_m: 0.12 # [m] d_crit (Sec 3.3.3)
  step_over_distance_m: 0.12          # [m] w of eq 3.6
  step_over_hysteresis_m: 0.0         # [m] hysteresis of Sec 3.3.3's choice (the thesis: none)
  step_over_latch_phase: 1.0          # [-] late-swing latch of Sec 3.3.3's choice (the thesis: none)
  edge_lookahead_m: 0.0               # [m] unsafe search past the desired foothold (the thesis: 0)
  edge_reach_check: false             # the other correction when Sec 3.3.3's choice is out of reach (not in the thesis)
  max_pair_rise_m: 0.38             # [m] a step-over rising (or dropping) more above the other pair's footholds is held (not in the thesis; 0: off)
  catch_up_pair_rise_m: 0.25        # [m] a push-back leaving more than this to the other pair steps over (not in the thesis; 0: off)
  hold_margin_m: 0.10               # [m] a held foot stays this far short of the unsafe band (>= placement_clearance_m; not in the thesis)
  step_over_safe_landing: true      # a step-over lands on safe terrain within reach, else it is held (not in the thesis)
  corrected_weight: [1.0, 1.0]        # [1/m^2] diag W_Corr (eq 3.8)
  previous_weight: [0.1, 0.1]         # [1/m^2] diag W_Prev (eq 3.9)
  max_leg_length_m: 0.60              # [m] HFE to foothold
  min_leg_length_m: 0.30              # [m] HFE to foothold, lower bound of the reach check
  min_polygon_radius_m: 0.05          # [m]
  max_polygon_radius_m: 0.30          # [m]
  polygon_num_edges: 8                # [-]
  placement_clearance_m: 0.04         # [m] safe terrain around a foot centre (8 samples at this radius)
  plane_collinear_tolerance_m2: 1.0e-6  # [m^2]
