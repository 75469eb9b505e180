add_library(stride_test_common malloc_counter.cc)
target_include_directories(stride_test_common PUBLIC ${PROJECT_SOURCE_DIR}/tests)
