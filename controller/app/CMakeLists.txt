add_library(stride_app controller_config.cc safety_layer.cc stand_behavior.cc control_loop.cc
            perception_pipeline.cc gait_scheduler.cc locomotion_planner.cc locomotion_controller.cc
            command_protocol.cc command_server.cc)
target_include_directories(stride_app PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_app PUBLIC stride_config stride_common stride_hal stride_model stride_estimation
                      stride_perception opencv_imgcodecs stride_gait stride_foothold
                      stride_swing stride_wbc stride_motion stride_motion_optimizer)

# the client of the command socket (stride cmd, tests): plain POSIX, no controller code
add_library(stride_command_client command_client.cc)
target_include_directories(stride_command_client PUBLIC ${PROJECT_SOURCE_DIR}/controller)

add_executable(stride-controller main.cc)
target_link_libraries(stride-controller PRIVATE stride_app stride_scenario CLI11::CLI11)
target_compile_definitions(stride-controller PRIVATE STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
