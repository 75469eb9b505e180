# Slack weights of the motion optimizer: the quadratic penalties on the softened
# kinematic rows (eq 4.33) and on the path-deviation slacks of z, pitch, roll
# (eq 4.17-4.18). 3 x 3 = 9 runs of the 0.4 m/s trot (about 5 min on 2 cores).
#   build/release/bin/stride sweep sweeps/slack_weights.yaml
description: slack penalties of eq 4.18 and 4.33 on the 0.4 m/s trot
scenario: scenarios/trot_forward.yaml
parameters:
  - {file: config/motion/motion_optimizer.yaml, key: slacks.soft_penalty.lambda_quad, values: [1.0e3, 1.0e4, 1.0e5]}
  - {file: config/motion/motion_optimizer.yaml, key: slacks.path_penalty.lambda_quad, values: [10.0, 100.0, 1000.0]}
