# stride_depth_models: pure depth sensor models applied to rendered images
# (stereo noise, SGBM stereo matching). Used by stride-sim; no MuJoCo, no rendering.
add_library(stride_depth_models stereo_noise.cc sgbm.cc)
target_include_directories(stride_depth_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(stride_depth_models PUBLIC stride_hal opencv_core opencv_imgproc opencv_calib3d)
