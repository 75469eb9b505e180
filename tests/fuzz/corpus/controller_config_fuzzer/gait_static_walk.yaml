gait
# Static walk: one leg swings at a time, four-leg stance phases between swings.
name: static_walk
stride_duration: 1.7   # [s]
horizon: 1.7           # [s] default optimization horizon (thesis Table 6.3)
legs:                 # phase_offset: touch-down stride phase; duty_factor: stance fraction
  LF: {phase_offset: 0.45, duty_factor: 0.8}
  RF: {phase_offset: 0.95, duty_factor: 0.8}
  LH: {phase_offset: 0.2, duty_factor: 0.8}
  RH: {phase_offset: 0.7, duty_factor: 0.8}
