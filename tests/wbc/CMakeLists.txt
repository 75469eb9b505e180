stride_add_test(NAME test_wbc
  SOURCES hierarchical_qp_test.cc wbc_dynamics_test.cc whole_body_controller_test.cc
          friction_and_config_test.cc
  LIBS stride_wbc stride_test_common)
