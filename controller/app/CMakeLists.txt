# stride_app: the controller's wiring (the loop, the locomotion controller and planner,
# the behaviours, the safety layer); stride-controller is main.cc on top of it.
add_library(stride_app controller_config.cc safety_layer.cc stand_behavior.cc control_loop.cc controller_runtime.cc
            realtime.cc tick_pacer.cc
            perception_pipeline.cc perception_worker.cc estimator_summary.cc map_service.cc map_terrain_query.cc
            locomotion_planner.cc locomotion_controller.cc run_log.cc)
target_include_directories(stride_app PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_app PUBLIC stride_config stride_common stride_hal stride_model stride_estimation
                      stride_perception opencv_imgcodecs stride_gait stride_foothold stride_command
                      stride_swing stride_wbc stride_motion stride_motion_optimizer)

add_executable(stride-controller main.cc)
target_link_libraries(stride-controller PRIVATE stride_app stride_ethercat CLI11::CLI11)
target_compile_definitions(stride-controller PRIVATE STRIDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
