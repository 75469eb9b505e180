add_library(stride_estimation state_estimator.cc contact_estimator.cc contact_config.cc
  ekf_model.cc ekf_config.cc kinematic_inertial_ekf.cc ekf_state_estimator.cc estimate_history.cc)
target_include_directories(stride_estimation PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_estimation PUBLIC stride_model stride_gait stride_config)
