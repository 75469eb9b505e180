add_library(stride_swing swing_trajectory.cc swing_timing.cc)
target_include_directories(stride_swing PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_swing PUBLIC Eigen3::Eigen stride_config stride_gait)
