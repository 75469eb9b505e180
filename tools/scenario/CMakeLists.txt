add_library(stride_scenario scenario.cc)
target_include_directories(stride_scenario PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_scenario PUBLIC stride_config stride_terrain_scenes)
