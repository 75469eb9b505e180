timeline
commands:
  - {t: 0.0, behavior: stand}
  - {t: 3.0, behavior: walk, gait: trot, velocity: [0.3, 0.0, 0.0]}
  - {t: 8.0, behavior: walk, gait: static_walk, velocity: [0.1, -0.05, 0.2]}
  - {t: 12.0, behavior: stand}
