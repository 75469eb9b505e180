stride_add_bench(NAME bench_perception
  SOURCES perception_bench.cc map_service_bench.cc
  LIBS stride_perception stride_depth_models opencv_imgproc stride_app)
# the analytic front camera of the perception tests (tests/test_support/ground_camera.h)
target_include_directories(bench_perception PRIVATE ${PROJECT_SOURCE_DIR}/tests)
