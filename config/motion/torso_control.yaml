# Torso orientation control (thesis Sec 4.1). Every key is required.
time_constant: 0.25   # [s] first-order low-pass filter on the adapted plane (Sec 4.1.2)
pitch_scale: 0.5      # [-] lambda in [0, 0.5]: pitch follows lambda x the terrain slope
nominal_height: 0.50  # [m] regularizer CoM height above the filtered plane; stride-controller replaces it
                      # with the stand's CoM height above the feet + locomotion.height_offset_m (controller config)
knot_spacing: 0.1     # [s] time between path-regularizer knots
