stride_add_bench(NAME bench_foothold SOURCES bench_foothold.cc LIBS stride_foothold)
target_include_directories(bench_foothold PRIVATE ${PROJECT_SOURCE_DIR}/tests)
