# stride_perception: elevation map fusion, map processing, foothold score (thesis ch. 2)
add_library(stride_perception elevation_map.cc map_processing.cc hole_filling.cc map_features.cc
            unsafe_search.cc map_drift_correction.cc perception_config.cc)
target_include_directories(stride_perception PUBLIC ${PROJECT_SOURCE_DIR}/controller)
target_link_libraries(stride_perception PUBLIC stride_hal stride_config Eigen3::Eigen
                      opencv_core opencv_imgproc)
