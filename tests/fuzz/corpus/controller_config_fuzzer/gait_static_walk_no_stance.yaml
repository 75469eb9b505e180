gait
# Static walk without four-leg stance phases: always three legs in stance.
name: static_walk_no_stance
stride_duration: 1.4   # [s]
horizon: 1.4           # [s] default optimization horizon (thesis Table 6.3)
legs:                 # phase_offset: touch-down stride phase; duty_factor: stance fraction
  LF: {phase_offset: 0.5, duty_factor: 0.75}
  RF: {phase_offset: 0.0, duty_factor: 0.75}
  LH: {phase_offset: 0.25, duty_factor: 0.75}
  RH: {phase_offset: 0.75, duty_factor: 0.75}
