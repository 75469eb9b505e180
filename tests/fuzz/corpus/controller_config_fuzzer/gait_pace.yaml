gait
# Pace: lateral pairs, short four-leg stance phases at the pair switch.
name: pace
stride_duration: 1.1   # [s]
horizon: 1.1           # [s] default optimization horizon (thesis Table 6.3)
legs:                 # phase_offset: touch-down stride phase; duty_factor: stance fraction
  LF: {phase_offset: 0.4, duty_factor: 0.6}
  RF: {phase_offset: 0.9, duty_factor: 0.6}
  LH: {phase_offset: 0.4, duty_factor: 0.6}
  RH: {phase_offset: 0.9, duty_factor: 0.6}
