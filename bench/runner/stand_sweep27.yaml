# 27 variants of the 10 s stand: the sweep report's benchmark (README "Reports and
# progress": `stride sweep bench/runner/stand_sweep27.yaml --name bench`, then
# `time stride report results/sweeps/stand_sweep27/bench`). The stand does not depend on
# these parameters: the variants differ in their configuration only.
description: sweep report benchmark (27 stand variants)
scenario: scenarios/stand.yaml
parameters:
  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.0, 0.25, 0.5]}
  - {file: config/motion/torso_control.yaml, key: time_constant, values: [0.2, 0.25, 0.3]}
  - {file: config/motion/motion_optimizer.yaml, key: slacks.soft_penalty.lambda_quad, values: [1.0e3, 1.0e4, 1.0e5]}
