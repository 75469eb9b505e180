add_library(stride_gait gait_pattern.cc gait_scheduler.cc)
target_include_directories(stride_gait PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_gait PUBLIC stride_config)
