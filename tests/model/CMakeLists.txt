stride_add_test(NAME test_model SOURCES robot_model_test.cc LIBS stride_model)
