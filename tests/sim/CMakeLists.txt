stride_add_test(NAME test_sim SOURCES drive_model_test.cc sim_world_test.cc ethercat_bridge_test.cc LIBS stride_sim_core
                stride_terrain_scenes)
add_subdirectory(depth_models)
add_subdirectory(sensors)
