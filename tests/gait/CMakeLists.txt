stride_add_test(NAME test_gait SOURCES test_gait_pattern.cc gait_scheduler_test.cc LIBS stride_gait)
