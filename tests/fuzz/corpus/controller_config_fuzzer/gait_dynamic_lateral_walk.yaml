gait
# Dynamic lateral walk: four-beat, overlapping swings, two or three legs in stance.
name: dynamic_lateral_walk
stride_duration: 1.0   # [s]
horizon: 1.0           # [s] default optimization horizon (thesis Table 6.3)
legs:                 # phase_offset: touch-down stride phase; duty_factor: stance fraction
  LF: {phase_offset: 0.65, duty_factor: 0.6}
  RF: {phase_offset: 0.15, duty_factor: 0.6}
  LH: {phase_offset: 0.4, duty_factor: 0.6}
  RH: {phase_offset: 0.9, duty_factor: 0.6}
