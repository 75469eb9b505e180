add_library(stride_wbc
  hierarchical_qp.cc
  friction_pyramid.cc
  wbc_dynamics.cc
  wbc_config.cc
  whole_body_controller.cc)
target_include_directories(stride_wbc PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_wbc PUBLIC stride_model stride_qp stride_config Eigen3::Eigen)
