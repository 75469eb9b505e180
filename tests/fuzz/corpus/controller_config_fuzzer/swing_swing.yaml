swing
# Swing-trajectory defaults (controller/swing; meanings in
# controller/swing/swing_trajectory.h). Every key is required; unknown keys are errors.
swing:
  apex_height_m: 0.10             # [m] above the higher of lift-off and target
  apex_phase: 0.5                 # [-] apex time / swing duration
  clearance_margin_m: 0.08        # [m] apex above the terrain-clearance hook's height
  retarget_freeze_time_s: 0.03    # [s] targets ignored this close to touch-down
  min_ascent_replan_time_s: 0.02  # [s] apex height kept this close to the apex
