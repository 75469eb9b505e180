stride_add_test(NAME test_terrain_scenes SOURCES scene_generator_test.cc terrain_look_test.cc LIBS stride_terrain_scenes mujoco::mujoco)
