stride_add_test(NAME test_estimation
  SOURCES contact_estimator_test.cc contact_estimator_mujoco_test.cc estimate_history_test.cc
  LIBS stride_estimation stride_test_common)
stride_add_test(NAME test_ekf
  SOURCES ekf_model_test.cc ekf_config_test.cc kinematic_inertial_ekf_test.cc kinematic_inertial_ekf_consistency_test.cc
  LIBS stride_estimation stride_test_common)
