stride_add_test(NAME test_hal SOURCES shm_transport_test.cc robot_types_test.cc LIBS stride_hal)
