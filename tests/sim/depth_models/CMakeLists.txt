stride_add_test(NAME test_depth_models
  SOURCES stereo_noise_test.cc sgbm_test.cc
  LIBS stride_depth_models opencv_imgproc)
