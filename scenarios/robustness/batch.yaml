# The robustness suite (README: Robustness suite): every case must pass its criteria.
#   nice -n 10 build/release/bin/stride batch --list scenarios/robustness/batch.yaml --name robustness
runs:
  - {scenario: trot_heavy_mu05_push150_090.yaml}
  - {scenario: trot_light_mu10_push150_270.yaml}
  - {scenario: trot_heavy_mu10_push150_000.yaml}
  - {scenario: trot_light_mu05_push150_180.yaml}
  - {scenario: trot_heavy_mu07_push100_045.yaml}
  - {scenario: trot_light_mu07_push60_225.yaml}
  - {scenario: static_walk_heavy_mu05_push150_090.yaml}
  - {scenario: static_walk_light_mu10_push150_270.yaml}
  - {scenario: static_walk_heavy_mu10_push100_000.yaml}
  - {scenario: static_walk_light_mu05_push100_180.yaml}
  - {scenario: static_walk_heavy_mu07_push60_135.yaml}
  - {scenario: static_walk_light_mu07_push120_315.yaml}
  - {scenario: trot_model_mismatch_push100_300.yaml}
  - {scenario: static_walk_model_mismatch_push80_060.yaml}
