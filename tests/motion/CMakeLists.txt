stride_add_test(NAME test_motion
  SOURCES test_spline_and_gradients.cc test_motion_solvers.cc
  LIBS stride_motion stride_motion_ipopt)
stride_add_test(NAME test_motion_long
  SOURCES test_motion_long.cc
  LIBS stride_motion stride_motion_ipopt
  LABELS long TIMEOUT 1800)
