stride_add_bench(NAME bench_wbc SOURCES bench_wbc.cc LIBS stride_wbc)
