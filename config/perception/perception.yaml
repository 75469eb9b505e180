# Perception defaults (controller/perception; meanings and units in elevation_map.h and
# map_processing.h). Every key is required; unknown keys are errors.
elevation_map:
  length_x_m: 3.0              # [m] robot-centric grid along odom x
  length_y_m: 3.0              # [m]
  resolution_m: 0.02           # [m] cell size
  sensor_baseline_m: 0.050     # [m] D435 stereo baseline
  sensor_sigma_disparity_px: 0.08  # [px] subpixel disparity noise at the fused resolution
  sensor_lateral_sigma_px: 0.5     # [px]
  min_range_m: 0.17            # [m] planar depth
  max_range_m: 4.0             # [m]
  pixel_stride: 1              # [px]
  min_height_relative_m: -2.0  # [m] relative to the base
  max_height_relative_m: 1.0   # [m]
  mahalanobis_threshold: 2.5   # [sigma]
  multi_height_noise_m2: 9.0e-7  # [m^2]
  min_variance_m2: 1.0e-6      # [m^2]
  max_variance_m2: 0.01        # [m^2]
  bound_sigma: 2.0             # [sigma]
  self_filter_margin_m: 0.02   # [m]
  visibility_cleanup: false
  visibility_pixel_stride: 4   # [px]
  visibility_margin_m: 0.03    # [m]
map_processing:
  submap_length_x_m: 3.0       # [m]
  submap_length_y_m: 3.0       # [m]
  fill_holes: true
  inpaint_radius_m: 0.06       # [m]
  max_fill_distance_m: 0.10    # [m]
  normal_radius_m: 0.06        # [m] PCA radius (thesis Sec 2.1.1)
  min_patch_cells: 6
  slope_weight: 0.5            # eq 2.1 weights and critical values
  slope_critical_rad: 0.7
  curvature_weight: 0.2
  curvature_critical: 0.2
  roughness_weight: 0.3
  roughness_critical_m: 0.05
  step_weight: 0.5
  step_critical_m: 0.12
  uncertainty_weight: 0.2
  uncertainty_critical_m: 0.2
  filled_uncertainty_m: 0.05
  binary_threshold: 0.5        # eq 2.2 s_thresh
  unknown_is_unsafe: false
map_drift_correction:          # perception/map_drift_correction.h: the map's height kept at the stance feet
  enabled: true                # false: measure the residual under the feet, never shift the map
  gain: 0.2                    # [1] fraction of the mean stance-foot residual removed per depth frame
  rate_gain: 0.0               # [1/s] integral gain of the drift rate (0: offset only; 0.1 wound up on a walk)
  deadband_m: 0.005            # [m] a mean residual within it is noise: the map stays
  max_rate_mps: 0.05           # [m/s] bound of the correction's speed
  max_dt_s: 0.2                # [s] longest frame gap credited to the rate bound
  max_residual_m: 0.08         # [m] a foot farther off the map is not used
  max_cell_variance_m2: 4.0e-4 # [m^2] a less certain cell under the foot is not used
  neighbourhood_radius_m: 0.04 # [m] half side of the square of cells averaged under the foot
  max_local_spread_m: 0.03     # [m] that square's height spread above which the foot is near an edge
  min_feet: 1                  # usable stance feet needed for a correction
