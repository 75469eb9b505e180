# stride_scenario: the reader of scenario files (scenarios/*.yaml). Used by stride-sim and
# by the stride CLI; below both, above terrain_scenes and the controller's command
# timeline (whose parser it reuses for the `commands:` section).
add_library(stride_scenario scenario.cc sensor_options.cc perturbation_options.cc)
target_include_directories(stride_scenario PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_scenario PUBLIC stride_config stride_command stride_hal stride_terrain_scenes)
