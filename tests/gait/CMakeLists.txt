stride_add_test(NAME test_gait SOURCES test_gait_pattern.cc LIBS stride_gait)
