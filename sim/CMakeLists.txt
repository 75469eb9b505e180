add_subdirectory(depth_models)
add_subdirectory(sensors)

# what stride-sim needs of a robot model and the model perturbations it applies: also for the
# runner's preflight, without the simulator's rendering and video
add_library(stride_sim_model model_perturbation.cc robot_model_check.cc)
target_include_directories(stride_sim_model PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_sim_model PUBLIC stride_hal stride_scenario mujoco::mujoco)

add_library(stride_sim_core drive_model.cc sim_world.cc state_log.cc offscreen_renderer.cc
            video_camera.cc video_recorder.cc csv_reader.cc video_overlay_log.cc
            video_overlay.cc video_replay.cc depth_camera.cc depth_render_thread.cc sim_session.cc sim_loop.cc ethercat_bridge.cc ethercat_loop.cc)
target_include_directories(stride_sim_core PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_sim_core PUBLIC stride_sim_model stride_hal stride_ethercat_emulator stride_common stride_scenario mujoco::mujoco
                      stride_depth_models stride_sim_sensors PkgConfig::OSMESA opencv_core opencv_imgproc opencv_videoio)

add_executable(stride-sim main.cc)
target_link_libraries(stride-sim PRIVATE stride_sim_core CLI11::CLI11)

# films a finished run again with the controller's footholds, support polygon and contact estimate
add_executable(stride-video video_replay_main.cc)
target_link_libraries(stride-video PRIVATE stride_sim_core CLI11::CLI11)
