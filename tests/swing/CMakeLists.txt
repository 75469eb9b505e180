stride_add_test(NAME test_swing SOURCES swing_trajectory_test.cc swing_timing_test.cc
                LIBS stride_swing stride_test_common)
