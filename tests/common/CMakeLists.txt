stride_add_test(NAME test_common SOURCES json_file_test.cc triple_buffer_test.cc rotations_test.cc
                duration_histogram_test.cc
                LIBS stride_common stride_test_common pthread)
