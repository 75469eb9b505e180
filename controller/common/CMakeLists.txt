add_library(stride_common json_file.cc duration_histogram.cc)
target_include_directories(stride_common PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_common PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
