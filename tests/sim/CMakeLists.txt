stride_add_test(NAME test_sim SOURCES drive_model_test.cc sim_world_test.cc LIBS stride_sim_core)
# offscreen rendering: the terrain look, the depth camera unaffected by it, the video camera
stride_add_test(NAME test_sim_video SOURCES offscreen_renderer_test.cc video_camera_test.cc video_recorder_test.cc
                LIBS stride_sim_core)
add_subdirectory(depth_models)
add_subdirectory(sensors)
