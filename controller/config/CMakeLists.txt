add_library(stride_config strict_yaml.cc)
target_include_directories(stride_config PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_config PUBLIC yaml-cpp Eigen3::Eigen)
