add_library(stride_model robot_model.cc)
target_include_directories(stride_model PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_model PUBLIC stride_hal mujoco::mujoco Eigen3::Eigen)
