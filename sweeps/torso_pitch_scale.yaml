# Torso pitch scaling lambda (thesis 4.1.2): the torso pitches by lambda x the slope of
# the plane through the stance feet. On flat ground that plane is level, so the walk
# must not depend on lambda: this sweep is the flat-ground check; point `scenario` at a
# step or stairs scenario to see the effect on rough terrain.
#   build/release/bin/stride sweep sweeps/torso_pitch_scale.yaml
description: torso pitch scaling lambda on the 0.4 m/s trot (flat ground)
scenario: scenarios/trot_forward.yaml
parameters:
  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.0, 0.25, 0.5]}
