stride_add_test(NAME test_motion
  SOURCES motion_problem_test.cc sqp_solver_test.cc motion_optimizer_test.cc
          torso_control_test.cc
  LIBS stride_motion stride_motion_ipopt stride_motion_optimizer stride_motion_synthetic stride_test_common)
stride_add_test(NAME test_motion_long
  SOURCES sqp_solver_long_test.cc
  LIBS stride_motion stride_motion_ipopt stride_motion_synthetic
  LABELS long TIMEOUT 1800)
