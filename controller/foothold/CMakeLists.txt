add_library(stride_foothold foothold_config.cc foothold_generator.cc terrain_correction.cc
                            terrain_placement.cc virtual_plane.cc)
target_include_directories(stride_foothold PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_foothold PUBLIC Eigen3::Eigen stride_qp stride_config)
