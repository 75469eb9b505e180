add_library(stride_terrain_scenes scene_params.cc scene_generator.cc terrain_box.cc terrain_look.cc
            terrain_texture.cc)
target_include_directories(stride_terrain_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stride_terrain_scenes PUBLIC stride_config opencv_core opencv_imgproc opencv_imgcodecs)
