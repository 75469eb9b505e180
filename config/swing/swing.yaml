# Swing-trajectory defaults (controller/swing; meanings in
# controller/swing/swing_trajectory.h). Every key is required; unknown keys are errors.
swing:
  apex_height_m: 0.08             # [m] above the higher of lift-off and target
  apex_phase: 0.5                 # [-] apex time / swing duration
  clearance_margin_m: 0.06        # [m] apex above the terrain-clearance hook's height
  retarget_freeze_time_s: 0.03    # [s] targets ignored this close to touch-down
  min_ascent_replan_time_s: 0.02  # [s] apex height kept this close to the apex
  extension_speed_mps: 0.4        # [m/s] a late touch-down moves the foot on down this fast
  max_extension_m: 0.10           # [m] at most this far below the planned target
  lift_phase: 0.25                # [-] over a step up the foot first lifts: no forward motion before this phase
  descend_phase: 0.25             # [-] over a step down it is over the target this long before touch-down
  terrain_step_m: 0.05            # [m] terrain this much above the lift-off / target makes the swing a step
