stride_add_bench(NAME bench_perception
  SOURCES perception_bench.cc map_service_bench.cc
  LIBS stride_perception stride_depth_models opencv_imgproc stride_app)
