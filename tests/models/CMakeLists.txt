stride_add_test(NAME test_models SOURCES anymal_model_test.cc LIBS stride_hal mujoco::mujoco)
