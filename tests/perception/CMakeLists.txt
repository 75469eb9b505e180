add_library(stride_perception_test_util STATIC ray_scene.cc)
target_link_libraries(stride_perception_test_util PUBLIC stride_perception mujoco::mujoco Eigen3::Eigen)

stride_add_test(NAME test_perception
  SOURCES elevation_map_test.cc map_features_test.cc map_processing_test.cc map_drift_correction_test.cc
          perception_config_test.cc
  LIBS stride_perception stride_perception_test_util stride_depth_models mujoco::mujoco
       opencv_photo stride_test_common)
