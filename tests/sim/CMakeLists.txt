stride_add_test(NAME test_sim SOURCES drive_model_test.cc LIBS stride_sim_core)
