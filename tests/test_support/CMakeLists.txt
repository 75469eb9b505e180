add_library(stride_test_common malloc_counter.cc)
target_include_directories(stride_test_common PUBLIC ${PROJECT_SOURCE_DIR}/tests)

# synthetic footholds and gait inputs for the motion optimizer's tests and benchmark
# (a testing fixture: not part of the shipped stride_motion library)
add_library(stride_motion_synthetic synthetic_motion_inputs.cc)
target_include_directories(stride_motion_synthetic PUBLIC ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_motion_synthetic PUBLIC stride_motion)
