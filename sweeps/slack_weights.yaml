# Slack weight of the motion optimizer's softened kinematic rows (eq 4.33): the
# quadratic penalty on letting a hip-to-foot distance leave its bounds. On the 15 cm
# step the hind legs come close to their reach while the front feet stand on the step,
# so the weight decides how far the plan stretches them. 3 runs of the 20 s trot up the
# step (about 2 min on 2 shared cores, --jobs 1). The path-deviation slacks of z, pitch,
# roll (eq 4.17-4.18, key slacks.path_penalty.lambda_quad, shipped 100) can be a second
# parameter: every combination runs (3 x 3 = 9 runs).
#   build/release/bin/stride sweep sweeps/slack_weights.yaml
description: kinematic slack penalty of eq 4.33 on the trot up the 15 cm step
scenario: scenarios/trot_step_up.yaml
parameters:
  - {file: config/motion/motion_optimizer.yaml, key: slacks.soft_penalty.lambda_quad, values: [1.0e3, 1.0e4, 1.0e5]}
