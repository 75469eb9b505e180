stride_add_test(NAME test_sim SOURCES drive_model_test.cc sim_world_test.cc model_perturbation_test.cc ethercat_bridge_test.cc LIBS stride_sim_core
                stride_terrain_scenes)
# offscreen rendering: the terrain look, the depth camera unaffected by it (and in its render
# thread), the video camera,
# the controller overlay and the replay of a run
stride_add_test(NAME test_sim_video SOURCES offscreen_renderer_test.cc depth_render_thread_test.cc video_camera_test.cc video_recorder_test.cc
                csv_reader_test.cc video_overlay_log_test.cc video_overlay_test.cc video_replay_test.cc
                LIBS stride_sim_core)
add_dependencies(test_sim_video stride-video)
add_subdirectory(depth_models)
add_subdirectory(sensors)
