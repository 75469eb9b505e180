stride_add_test(NAME test_estimation
  SOURCES contact_estimator_test.cc contact_estimator_mujoco_test.cc
  LIBS stride_estimation stride_test_common)
