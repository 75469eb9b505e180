stride_add_test(NAME test_motion
  SOURCES test_spline_and_gradients.cc test_motion_solvers.cc test_motion_optimizer.cc
          torso_control_test.cc
  LIBS stride_motion stride_motion_ipopt stride_motion_optimizer stride_motion_synthetic stride_test_common)
stride_add_test(NAME test_motion_long
  SOURCES test_motion_long.cc
  LIBS stride_motion stride_motion_ipopt stride_motion_synthetic
  LABELS long TIMEOUT 1800)
