# 9 variants of the 10 s stand for bench/runner/sweep_backends_bench.sh: the same sweep
# locally and on the single-node Slurm test cluster. The stand does not depend on these
# torso parameters: the variants differ in their configuration only.
description: sweep backend benchmark (nine stand variants)
scenario: scenarios/stand.yaml
parameters:
  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.0, 0.25, 0.5]}
  - {file: config/motion/torso_control.yaml, key: time_constant, values: [0.2, 0.25, 0.3]}
