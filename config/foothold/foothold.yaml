# Foothold generator defaults (controller/foothold; thesis chapter 3). Meanings in
# controller/foothold/foothold_config.h. Every key is required; unknown keys are errors.
foothold:
  default_offset_lf_m: [0.02, 0.11]   # [m] LF offset from the projected HFE; mirrored per leg
  feedforward_stance_fraction: 0.5    # [-] w_FF = this * stance duration (eq 3.1)
  feedback_gain: 1.0                  # [-] w_FB (eq 3.2)
  gravity_mps2: 9.81                  # [m/s^2]
  terrain_correction: true
  # edge avoidance tuned on the step scenarios (thesis defaults 0.05 / 0.08 / 0.12 / 0.12
  # let the hind shanks touch a 15 cm riser): feet stay farther from edges, step over earlier
  edge_sigma_m: 0.10                 # [m] sigma (eq 3.4)
  edge_peak_shift_m: 0.15             # [m] largest push away from an edge (eq 3.4 peak)
  edge_rule: previous_distance       # push back or step over (Sec 3.3.3): previous_distance (the thesis) | desired_side
  step_over_critical_distance_m: 0.25 # [m] d_crit (Sec 3.3.3)
  step_over_distance_m: 0.15          # [m] w of eq 3.6
  step_over_hysteresis_m: 0.03        # [m] a step keeps Sec 3.3.3's choice unless the distance moves this far past d_crit (not in the thesis; 0: off)
  step_over_latch_phase: 0.5          # [-] from this swing phase on a swing keeps the last cycle's Sec 3.3.3 choice (not in the thesis; 1: off)
  edge_lookahead_m: 0.10              # [m] the unsafe search goes on this far past the desired foothold, for steps along the commanded travel (thesis: 0)
  edge_reach_check: false             # the other correction when Sec 3.3.3's choice is out of reach (not in the thesis; off: foothold_config.h says why)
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
