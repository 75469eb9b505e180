stride_add_test(NAME test_gait SOURCES gait_pattern_test.cc gait_scheduler_test.cc LIBS stride_gait)
