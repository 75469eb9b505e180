# Torso pitch scaling lambda (thesis Sec 4.1.2): the torso pitches by lambda x the slope of
# the plane through the stance feet. On the 15 cm step that plane tilts while the front
# feet stand on the step and the hind feet below it, so lambda changes the pitch, the
# hind legs' stretch (hip-to-foot distance) and the tilt; on flat ground it could not
# matter. 3 runs of the 20 s trot up the step (2 min on 2 shared cores, --jobs 1; measured:
# lambda 0 fails the hip-to-foot limits, 0.2989 and 0.6203 m, 0.25 and 0.5 pass).
#   build/release/bin/stride sweep sweeps/torso_pitch_scale.yaml
description: torso pitch scaling lambda on the trot up the 15 cm step
scenario: scenarios/trot_step_up.yaml
parameters:
  - {file: config/motion/torso_control.yaml, key: pitch_scale, values: [0.0, 0.25, 0.5]}
