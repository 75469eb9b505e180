stride_add_bench(NAME bench_estimation SOURCES bench_estimation.cc LIBS stride_estimation)
# the synthetic trot of the EKF's tests (a header-only fixture in tests/estimation)
stride_add_bench(NAME bench_ekf SOURCES bench_ekf.cc LIBS stride_estimation)
target_include_directories(bench_ekf PRIVATE ${PROJECT_SOURCE_DIR}/tests)
