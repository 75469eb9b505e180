gait
# Flying (running) trot: diagonal pairs with full-flight phases between them.
name: flying_trot
stride_duration: 0.65   # [s]
horizon: 0.65           # [s] default optimization horizon (thesis Table 6.3)
legs:                 # phase_offset: touch-down stride phase; duty_factor: stance fraction
  LF: {phase_offset: 0.0, duty_factor: 0.4}
  RF: {phase_offset: 0.5, duty_factor: 0.4}
  LH: {phase_offset: 0.5, duty_factor: 0.4}
  RH: {phase_offset: 0.0, duty_factor: 0.4}
